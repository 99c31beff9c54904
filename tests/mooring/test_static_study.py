"""`analogsim mooring study --phase static` as a sweep: one row per page, resumable."""
import csv

import pytest

from analogsim.mooring import phase1 as p1


@pytest.mark.slow
def test_static_study_rows_and_resume(tmp_path):
    rep = p1.run_static_study(tmp_path, pages=[38, 62], relax_mode="cascade", progress=False)
    assert rep.failed == 0 and rep.cases == 2
    rows = list(csv.DictReader(open(tmp_path / "results.csv")))
    assert [int(r["page"]) for r in rows] == [38, 62]
    for r in rows:
        assert r["converged"] == "true" and int(r["overloads"]) == 0
        assert float(r["y_max_err_pct"]) < 2.0   # profile 3: the 2 % bar
    assert (tmp_path / "page_38" / "printout.txt").is_file()
    again = p1.run_static_study(tmp_path, pages=[38, 62], relax_mode="cascade", progress=False)
    assert again.resumed == 2 and again.ran == 0
