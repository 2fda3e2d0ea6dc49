"""The package's copy of the thesis's tables (for `reproduce`) against the tests' copy.

Both were typed from the seed separately; a typing slip in either shows up here. Also: the
README's comparison block is the generated docs/thesis_comparison.md, and that file's thesis
column is the thesis's.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from robopath.reproduce import thesis_tables

from conftest import ROOT
from thesis_data import EX2_FINAL, EX2_INITIAL, H_MIN_BEZIER, T2, T3, T5, T6, T8, T9

CURVES = ("bezier", "bspline", "parabolic")


@pytest.fixture(scope="module")
def package():
    return thesis_tables()


def test_knots_and_joint_tables(package):
    for c in CURVES:
        np.testing.assert_array_equal(package["example1"]["knots"][c], T2[c])
        np.testing.assert_array_equal(package["example1"]["joints"][c], T3[c])
        np.testing.assert_array_equal(package["example2"]["knots"][c], T8[c])
        np.testing.assert_array_equal(package["example2"]["joints"][c], T9[c])


def test_optimisation_tables(package):
    for c in CURVES:
        assert package["example1"]["totals"][c] == [T5[c][3], T5[c][5], T5[c][7]]
        assert package["example1"]["optimum"][c] == T6[c]
        assert package["example2"]["totals"][c] == [total for _, total in EX2_FINAL[c]]
        assert package["example2"]["finals"][c] == [h for h, _ in EX2_FINAL[c]]
    assert package["example2"]["initial_sets"] == EX2_INITIAL
    assert package["lower_bound"]["bezier_example1"] == H_MIN_BEZIER


def test_printed_totals_are_the_sums_of_printed_intervals():
    """The thesis's totals equal the sums of its intervals to its rounding (a typo check)."""
    for c in CURVES:
        assert sum(T6[c]) == pytest.approx(T5[c][7], abs=0.003)
        for h, total in EX2_FINAL[c]:
            assert sum(h) == pytest.approx(total, abs=0.003)
    # Tables 10-12 print the initial totals 24, 33.5, 35.4, 32.9, 38.4, 38.3.
    np.testing.assert_allclose([sum(h0) for h0 in EX2_INITIAL], [24, 33.5, 35.4, 32.9, 38.4, 38.3])


def test_readme_comparison_is_the_generated_one():
    generated = (ROOT / "docs" / "thesis_comparison.md").read_text()
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- reproduce:begin -->\n(.*?)<!-- reproduce:end -->", readme, re.S)
    assert block and block.group(1) == generated
    thesis = {(1, c): [T5[c][3], T5[c][5], T5[c][7]] for c in CURVES}
    thesis.update({(2, c): [t for _, t in EX2_FINAL[c]] for c in CURVES})
    seen = 0
    for row in generated.splitlines():
        cells = [x.strip() for x in row.strip("|").split("|")]
        if len(cells) == 9 and cells[0] and cells[2][0].isdigit():
            curve = {"Bezier": "bezier", "B-spline (k=4)": "bspline", "Parabolic": "parabolic"}[
                cells[0]]
            example = 2 if cells[1].startswith("set") else 1
            assert float(cells[2]) in thesis[(example, curve)]
            assert float(cells[3]) <= float(cells[2]) and float(cells[5]) <= float(cells[2])
            seen += 1
    assert seen == 27
