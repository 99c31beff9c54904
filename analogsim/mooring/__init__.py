"""TR65-79 buoy-mooring models (GM Defense Research Labs, 1965).

``statics``: the Phase I lumped-parameter static equations (Appendix, eqs 1-20), a direct
equilibrium solver and the reduction to the report's "Cable configurations and tensions" table.
The fitted constants live in ``data/constants.yaml`` (written by ``tools/fit_constants.py``).
"""
