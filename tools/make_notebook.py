"""Write docs/notebook.ipynb, the example notebook (run by tests/test_notebook.py).

    python tools/make_notebook.py
"""
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

CELLS = [
    ("md", "# analogsim in a notebook\n\nLoad an example patch, look at it, run it, plot it, "
           "and take the traces into pandas. (Run from any folder: the examples are installed "
           "with the package.)"),
    ("code", "import analogsim\n"
             "patch = analogsim.load(analogsim.example_path(\"spring_mass\"))\n"
             "patch   # the block diagram and the inventory"),
    ("code", "result = analogsim.run(patch)\n"
             "result  # the run summary: lamps, peaks, and the traces"),
    ("code", "fig = result.plot()\nfig"),
    ("code", "df = result.to_dataframe()\ndf.head()"),
    ("md", "A patch from text, and one from a dictionary: a first-order lag "
           "`tau y' + y = 1` with tau = 2 s: the integrator sums 0.5 (-REF) and 0.5 of its own "
           "output, so `I' = 50 - I/2`; after one time constant y = I/100 = 1 - 1/e."),
    ("code", "lag = analogsim.loads(\"\"\"\n"
             "analogsim: 1\n"
             "title: lag\n"
             "machine: pace-231r\n"
             "components:\n"
             "  I01: {type: integrator, ic: 0}\n"
             "  P01: {type: pot, setting: 0.5}\n"
             "  P02: {type: pot, setting: 0.5}\n"
             "wires:\n"
             "  - -REF -> P01\n"
             "  - P01 -> I01.in1\n"
             "  - I01 -> P02\n"
             "  - P02 -> I01.in2\n"
             "run: {duration: 2.0, record_interval: 0.01}\n"
             "\"\"\")\n"
             "r = analogsim.run(lag)\n"
             "y = r.final(\"I01\") / 100\n"
             "import math\n"
             "assert abs(y - (1 - math.exp(-1))) < 1e-6, y\n"
             "y"),
    ("code", "as_dict = {\"analogsim\": 1, \"machine\": \"pace-231r\",\n"
             "           \"components\": {\"I01\": {\"type\": \"integrator\", \"ic\": -50}},\n"
             "           \"run\": {\"duration\": 1.0}}\n"
             "held = analogsim.run(analogsim.loads(as_dict))\n"
             "assert held.final(\"I01\") == 50.0   # no input: the output stays at -IC\n"
             "held.to_dataframe(all=True).tail(2)"),
]


def build():
    nb = new_notebook()
    nb.cells = [new_markdown_cell(src) if kind == "md" else new_code_cell(src)
                for kind, src in CELLS]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    return nb


if __name__ == "__main__":
    path = Path(__file__).resolve().parents[1] / "docs" / "notebook.ipynb"
    nbformat.write(build(), str(path))
    print(f"wrote {path}")
