"""The bad-input catalogue (issue 7): every invalid input is refused with one clear message.

Through the CLI (a subprocess each): exit status 2, exactly one ``error:`` line on stderr naming the
parameter, no traceback, nothing on stdout, nothing written into the output directory. Through the
API: :class:`~fem_rodmatrix.errors.ParameterError` whose ``parameter`` is the one named.

``docs/bad_input.md`` is generated from this catalogue with the messages the code gives today::

    .venv/bin/python tests/test_bad_input.py --markdown docs/bad_input.md
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
OUT = "OUT"  # placeholder in argv: the (not yet existing) output directory of the case
FILE = "FILE"  # placeholder: an existing regular file (a path below it cannot be a directory)

STUDY_HEAD = '[study]\nname = "bad"\nends = ["pinned"]\n[eta]\nstart = 1e5\nstop = 2e5\npoints = 2\n'
STUDY_FILES = {
    "malformed.toml": '[study]\nname = "bad"\n[eta\nstart = 1e5\n',
    "unknown_case_key.toml": STUDY_HEAD + '[[case]]\nmodel = "axisym"\nmesh_level = "coarse"\n',
    "unknown_section.toml": STUDY_HEAD + '[solver]\nmethod = "full"\n[[case]]\nmodel = "winkler"\n',
    "no_case.toml": STUDY_HEAD,
    "string_number.toml": STUDY_HEAD.replace("points = 2", 'points = 2\n[rod]\nlength_m = "0.097"')
    + '[[case]]\nmodel = "winkler"\n',
    "rod_not_a_table.toml": 'rod = 5\n' + STUDY_HEAD + '[[case]]\nmodel = "winkler"\n',
    "study_not_a_table.toml": 'study = 5\n[[case]]\nmodel = "winkler"\n',
    "eta_not_a_table.toml": 'eta = ["a"]\n[[case]]\nmodel = "winkler"\n',
    "case_not_tables.toml": 'case = [1]\n' + STUDY_HEAD,
    "single_case_table.toml": STUDY_HEAD + '[case]\nmodel = "winkler"\n',
    "not_utf8.toml": b"\xff\xfe[\x00s\x00t\x00u\x00d\x00y\x00]\x00",
    "pb_no_points.toml": '[study]\nname = "pb"\n[postbuckle]\nstrain = 0.05\n',
    "pb_bad_strain.toml": '[study]\nname = "pb"\n[postbuckle]\nstrain = 0.5\n[points]\nk = [100]\n',
    "pb_paper_column.toml": '[study]\nname = "pb"\n[points]\nk = [100, 200]\npaper_b_over_a = [0.1]\n',
    "pb_unknown_key.toml": '[study]\nname = "pb"\n[postbuckle]\nstrains = 0.05\n[points]\nk = [100]\n',
}
STUDY_JSON = json.dumps({"name": "bad", "description": "", "matrix": {"radius_m": 0.01, "poisson": 0.495},
                         "rod": {"youngs_modulus_pa": 59e9, "radius_m": 101.5e-6, "length_m": 0.097}})
#: sweep directories the report cases read (``OUT-...`` in argv): file name -> content
RUN_DIRS = {
    f"{OUT}-damaged": {"results.json": '{"rows": ['},
    f"{OUT}-no-study": {"results.json": json.dumps({"rows": [{"label": "a", "ends": "pinned", "eta": 1e5, "f_cr": 50.0,
                                                              "modes": [{"f": 50.0}], "winkler_eq7_f_cr": 50.0}]})},
    f"{OUT}-incomplete-rows": {"results.json": '{"rows": [{"label": "a", "ends": "pinned", "eta": 1e5}]}',
                               "study.json": STUDY_JSON},
}
#: a result row the report reads, with one field of the wrong type (issue 11): directory -> (field, value)
_ROW = {"label": "a", "ends": "pinned", "eta": 1e5, "f_cr": 60.0, "modes": [{"f": 60.0}], "winkler_eq7_f_cr": 60.0}
for _field, _value in (("f_cr", "abc"), ("eta", None), ("modes", "x")):
    RUN_DIRS[f"{OUT}-row-{_field}-{type(_value).__name__}"] = {
        "results.json": json.dumps({"rows": [_ROW, {**_ROW, "eta": 2e5, _field: _value}]}), "study.json": STUDY_JSON}

#: (id, argv after ``fem-rodmatrix``, the parameter the message must name, what it is)
CLI_CASES = [
    # numbers
    ("eta-not-a-number", ["buckle", "--eta", "abc"], "--eta", "non-numeric value (argparse)"),
    ("eta-negative", ["buckle", "--eta", "-1"], "eta", "negative eta"),
    ("eta-nan", ["buckle", "--eta", "nan"], "eta", "NaN"),
    ("eta-too-large", ["buckle", "--eta", "1e13"], "eta", "eta beyond any mesh (n_cr ~ 600)"),
    ("modes-not-an-integer", ["buckle", "--eta", "1e5", "--modes", "2.5"], "--modes", "non-integer count (argparse)"),
    ("modes-too-few", ["buckle", "--eta", "1e5", "--modes", "1"], "modes", "fewer than 2 modes"),
    # moduli and lengths
    ("rod-modulus-zero", ["buckle", "--eta", "1e5", "--rod-youngs-modulus-pa", "0"], "rod_youngs_modulus_pa",
     "non-positive modulus"),
    ("rod-radius-negative", ["buckle", "--eta", "1e5", "--rod-radius-m=-1e-4"], "rod_radius_m",
     "negative length"),
    ("length-zero", ["buckle", "--eta", "1e5", "--length-m", "0"], "length_m", "zero length"),
    ("matrix-radius-zero", ["buckle", "--eta", "1e5", "--matrix-radius-m", "0"], "matrix_radius_m",
     "zero matrix radius"),
    ("rod-equals-matrix-radius", ["buckle", "--eta", "1e5", "--rod-radius-m", "0.01"], "rod_radius_m", "a = R"),
    ("rod-wider-than-matrix", ["buckle", "--eta", "1e5", "--rod-radius-m", "0.02"], "rod_radius_m", "a > R"),
    ("rod-longer-radius-than-length", ["winkler", "--ends", "pinned", "--k", "1", "--rod-radius-m", "0.2",
                                       "--matrix-radius-m", "0.5"], "rod_radius_m", "a >= L"),
    ("rod-too-slender", ["buckle", "--eta", "1e5", "--rod-radius-m", "1e-120"], "rod_radius_m",
     "slenderness L/a > 1e6 (the exact foundation overflows)"),
    ("matrix-modulus-negative", ["buckle", "--matrix-youngs-modulus-pa=-3", "--level", "coarse"],
     "matrix_youngs_modulus_pa", "negative E_m given instead of eta"),
    ("eta-and-matrix-modulus", ["buckle", "--eta", "1e5", "--matrix-youngs-modulus-pa", "5000"],
     "--matrix-youngs-modulus-pa", "both eta and E_m (argparse)"),
    # Poisson ratio and formulation
    ("poisson-half", ["buckle", "--eta", "1e5", "--matrix-poisson", "0.5"], "matrix_poisson",
     "nu = 0.5 (any formulation)"),
    ("mixed-form-at-poisson-zero", ["buckle", "--eta", "1e5", "--level", "coarse", "--matrix-poisson", "0"],
     "formulation", "mixed form at nu = 0 (lambda = 0)"),
    ("poisson-above-half", ["buckle", "--eta", "1e5", "--matrix-poisson", "0.7"], "matrix_poisson", "nu > 0.5"),
    ("displacement-form-near-incompressible", ["buckle", "--eta", "1e5", "--matrix-poisson", "0.4999",
                                               "--formulation", "displacement"], "formulation",
     "nu > 0.499 without the mixed formulation"),
    ("formulation-unknown", ["buckle", "--eta", "1e5", "--formulation", "hybrid"], "formulation",
     "unknown formulation"),
    # names
    ("ends-unknown", ["buckle", "--eta", "1e5", "--ends", "fixed"], "ends", "unknown rod end condition"),
    ("outer-unknown", ["buckle", "--eta", "1e5", "--outer", "bogus"], "outer", "unknown outer-surface condition"),
    ("matrix-ends-unknown", ["buckle", "--eta", "1e5", "--matrix-ends", "welded"], "matrix_ends",
     "unknown matrix-end condition"),
    ("coupling-line-axisym", ["buckle", "--eta", "1e5", "--coupling", "line"], "coupling",
     "line coupling with the harmonic model"),
    ("coupling-unknown-3d", ["buckle", "--model", "3d", "--eta", "1e5", "--coupling", "tube"], "coupling",
     "unknown coupling"),
    ("model-unknown", ["buckle", "--eta", "1e5", "--model", "2d"], "model", "unknown model"),
    ("solver-unknown", ["buckle", "--eta", "1e5", "--solver", "magic"], "solver", "unknown solver"),
    ("winkler-foundation-unknown", ["winkler", "--ends", "pinned", "--eta", "1e5", "--foundation", "eq9"],
     "foundation", "unknown foundation model"),
    ("winkler-outer-fixed", ["winkler", "--ends", "clamped", "--eta", "1e5", "--outer", "fixed"], "outer",
     "outer surface without an exact foundation"),
    ("winkler-k-negative", ["winkler", "--ends", "pinned", "--k", "-1"], "k", "negative spring stiffness"),
    # meshes
    ("mesh-level-unknown", ["buckle", "--eta", "1e5", "--level", "ultra"], "mesh level", "unknown mesh level"),
    ("n-x-too-small", ["buckle", "--eta", "1e5", "--n-x", "2"], "n_x", "too few axial elements"),
    ("element-larger-than-rod", ["buckle", "--eta", "1e5", "--rod-element-size-m", "0.2"], "rod_element_size_m",
     "element longer than the rod"),
    ("element-impossibly-small", ["buckle", "--eta", "1e5", "--rod-element-size-m", "1e-9"], "rod_element_size_m",
     "1e8 axial elements (would exhaust memory)"),
    ("refine-too-much", ["buckle", "--eta", "1e5", "--refine", "5"], "refine", "1.5e6 x 768 meridian cells"),
    ("element-impossibly-small-3d", ["buckle", "--model", "3d", "--eta", "1e5", "--rod-element-size-m", "1e-6"],
     "rod_element_size_m", "a 3D mesh of ~4e8 dofs"),
    ("under-resolved", ["buckle", "--eta", "1e7", "--level", "coarse"], "rod_element_size_m",
     "critical half-wavelength under-resolved (n = 18 on 24 elements)"),
    ("mesh-grading", ["mesh", "--grading", "5"], "grading", "grading outside [1, 3]"),
    ("mesh-elements-around", ["mesh", "--elements-around-hole", "10"], "elements_around_hole",
     "too few elements around the hole"),
    ("radial-layers-too-few", ["buckle", "--eta", "1e5", "--level", "coarse", "--n-r", "2"], "n_r",
     "2 radial layers for R/a = 98 (estimated f error 42 %)"),
    # output locations
    ("vtk-below-a-file", ["buckle", "--eta", "1e5", "--level", "coarse", "--vtk", f"{FILE}/vtk"], "vtk",
     "VTK directory below a regular file"),
    ("vtk-unwritable", ["buckle", "--eta", "1e5", "--level", "coarse", "--vtk", "/proc/fem-rodmatrix-test/vtk"],
     "vtk", "VTK directory that cannot be created"),
    ("mesh-out-below-a-file", ["mesh", "--level", "coarse", "--out", f"{FILE}/mesh"], "out",
     "mesh output below a regular file"),
    ("mesh-out-is-a-directory", ["mesh", "--level", "coarse", "--out", "."], "out",
     "mesh output stem that is a directory"),
    ("mesh-out-without-cache", ["mesh", "--level", "coarse", "--no-cache", "--out", f"{OUT}/mesh"], "out",
     "mesh output with --no-cache (checked before gmsh runs)"),
    ("plot-not-png", ["winkler-plot", "--out", f"{OUT}/x.jpg"], "out", "plot file that is not .png"),
    ("sweep-out-is-a-file", ["sweep", "--study", "template", "--out", FILE], "--out", "sweep directory is a file"),
    ("sweep-out-unwritable", ["sweep", "--study", "template", "--out", "/proc/fem-rodmatrix-test"], "--out",
     "sweep directory that cannot be created"),
    # study files and overrides
    ("study-unknown", ["sweep", "--study", "nonexistent", "--out", OUT], "--study", "no such study"),
    ("study-malformed", ["sweep", "--study", "malformed.toml", "--out", OUT], "--study", "malformed TOML"),
    ("study-unknown-key", ["sweep", "--study", "unknown_case_key.toml", "--out", OUT], "case.0.mesh_level",
     "unknown key in a [[case]]"),
    ("study-unknown-section", ["sweep", "--study", "unknown_section.toml", "--out", OUT], "study file.solver",
     "unknown section"),
    ("study-without-case", ["sweep", "--study", "no_case.toml", "--out", OUT], "case", "no [[case]] table"),
    ("study-string-number", ["sweep", "--study", "string_number.toml", "--out", OUT], "length_m",
     "a number written as a string"),
    ("study-rod-not-a-table", ["sweep", "--study", "rod_not_a_table.toml", "--out", OUT], "rod",
     "a section that is a number (rod = 5)"),
    ("study-head-not-a-table", ["sweep", "--study", "study_not_a_table.toml", "--out", OUT], "study",
     "the [study] section is a number (study = 5)"),
    ("study-eta-not-a-table", ["sweep", "--study", "eta_not_a_table.toml", "--out", OUT], "eta",
     "a section that is an array (eta = [\"a\"])"),
    ("study-case-not-tables", ["sweep", "--study", "case_not_tables.toml", "--out", OUT], "case",
     "case entries that are not tables (case = [1])"),
    ("set-into-single-case-table", ["sweep", "--study", "single_case_table.toml", "--set", "case.modes=3", "--out",
                                    OUT], "case", "a case override on a single [case] table"),
    ("set-into-non-table", ["sweep", "--study", "rod_not_a_table.toml", "--set", "rod.length_m=0.1", "--out", OUT],
     "rod", "an override into a section that is a number"),
    ("study-not-utf8", ["sweep", "--study", "not_utf8.toml", "--out", OUT], "--study", "a UTF-16 study file"),
    ("eta-range-reversed", ["sweep", "--study", "paper_fe", "--set", "eta.start=3e5", "--out", OUT], "eta.stop",
     "reversed eta range"),
    ("eta-range-empty", ["sweep", "--study", "paper_fe", "--set", "eta.stop=0.54e5", "--out", OUT], "eta.stop",
     "empty eta range (start = stop, 50 points)"),
    ("eta-points-zero", ["sweep", "--study", "paper_fe", "--set", "eta.points=0", "--out", OUT], "eta.points",
     "no eta points"),
    ("case-modes-fraction", ["sweep", "--study", "template", "--set", "case.modes=2.5", "--out", OUT], "case.0.modes",
     "a fractional mode count"),
    ("eta-start-text", ["sweep", "--study", "paper_fe", "--set", "eta.start=abc", "--out", OUT], "eta.start",
     "non-numeric value in an override"),
    ("rod-radius-boolean", ["sweep", "--study", "paper_fe", "--set", "rod.radius_m=true", "--out", OUT],
     "rod_radius_m", "a boolean where a length belongs"),
    ("case-mesh-unknown", ["sweep", "--study", "paper_fe", "--set", "case.mesh=ultra", "--out", OUT], "case.0.mesh",
     "unknown mesh level in a case"),
    ("study-ends-unknown", ["sweep", "--study", "paper_fe", "--set", 'study.ends=["fixed"]', "--out", OUT],
     "study.ends", "unknown end condition in a study"),
    ("set-without-value", ["sweep", "--study", "paper_fe", "--set", "garbage", "--out", OUT], "--set",
     "override without key=value"),
    ("case-eta-values-empty", ["sweep", "--study", "paper_fe", "--set", "case.eta_values=[]", "--out", OUT],
     "case.0.eta_values", "empty eta list"),
    ("sweep-under-resolved", ["sweep", "--study", "paper_fe", "--set", "eta.stop=1e9", "--out", OUT],
     "case.0.mesh", "eta range the case's mesh cannot resolve (refused before anything is written)"),
    ("sweep-winkler-outer-fixed", ["sweep", "--study", "template", "--set", "case.1.outer=fixed", "--out", OUT],
     "case.1.outer", "exact-finite Winkler case with a fixed outer surface (refused before anything is written)"),
    ("report-damaged", ["report", f"{OUT}-damaged"], "run directory", "damaged results.json"),
    ("report-without-study", ["report", f"{OUT}-no-study"], "run directory", "no study.json beside the results"),
    ("report-incomplete-rows", ["report", f"{OUT}-incomplete-rows"], "run directory",
     "result rows without modes, f_cr, ... (refused before any plot)"),
    # issue 11: sweep data safety, paths, study validation (sweep / study)
    ("sweep-label-number", ["sweep", "--study", "template", "--set", "case.label=5", "--out", OUT], "case.0.label",
     "a number as case label"),
    ("sweep-label-array", ["sweep", "--study", "template", "--set", "case.label=[1]", "--out", OUT], "case.0.label",
     "an array as case label"),
    ("sweep-label-date", ["sweep", "--study", "template", "--set", "case.1.label=1979-05-27", "--out", OUT],
     "case.1.label", "a TOML date as case label"),
    ("sweep-label-escapes", ["sweep", "--study", "template", "--set", "case.0.label=../../../ESCAPED", "--out", OUT],
     "case.0.label", "a label that would write outside --out"),
    ("sweep-label-absolute", ["sweep", "--study", "template", "--set", "case.0.label=/tmp/ABSOLUTE", "--out", OUT],
     "case.0.label", "an absolute path as label"),
    ("sweep-label-control", ["sweep", "--study", "template", "--set", 'case.0.label="a\\nb"', "--out", OUT],
     "case.0.label", "a label with a newline"),
    ("sweep-name-escapes", ["sweep", "--study", "template", "--set", "study.name=../../ESCNAME"], "study.name",
     "a study name that would put the default runs/NAME elsewhere"),
    ("sweep-name-date", ["sweep", "--study", "template", "--set", "study.name=1979-05-27T07:32:00Z", "--out", OUT],
     "study.name", "a TOML date-time as study name"),
    ("sweep-description-date", ["sweep", "--study", "template", "--set", "study.description=1979-05-27", "--out",
                                OUT], "study.description", "a TOML date as description"),
    ("sweep-winkler-modes-huge", ["sweep", "--study", "template", "--set", "case.modes=1e9", "--out", OUT],
     "case.0.modes", "a Winkler case with 1e9 modes (was refused as n_modes after files were written)"),
    ("sweep-eta-values-beyond", ["sweep", "--study", "template", "--set", "case.eta_values=[1e13]", "--out", OUT],
     "case.0.eta_values", "eta_values beyond ETA_MAX (was refused after files were written)"),
    ("sweep-eta-stop-beyond", ["sweep", "--study", "template", "--set", "eta.stop=1e13", "--out", OUT], "eta.stop",
     "an eta grid beyond ETA_MAX"),
    ("sweep-eta-points-cap", ["sweep", "--study", "template", "--set", "eta.points=1e7", "--out", OUT], "eta.points",
     "1e7 points (ran 10 min, 1.3 GB): beyond MAX_POINTS"),
    ("sweep-duplicate-case", ["sweep", "--study", "template", "--set", "case.1.foundation=eq7", "--out", OUT],
     "case.1", "two cases with the same settings"),
    ("sweep-duplicate-label", ["sweep", "--study", "template", "--set", "case.1.label=winkler-eq7", "--out", OUT],
     "case.1.label", "one label for two different cases"),
    ("sweep-duplicate-ends", ["sweep", "--study", "template", "--set", 'study.ends=["pinned", "pinned"]', "--out",
                              OUT], "study.ends", "an end condition twice"),
    ("sweep-duplicate-eta", ["sweep", "--study", "template", "--set", "case.eta_values=[1e5, 1.00000000000001e5]",
                             "--out", OUT], "case.0.eta_values", "eta values equal to 12 digits"),
    ("sweep-duplicate-grid-eta", ["sweep", "--study", "template", "--set", "eta.start=1e5", "--set",
                                  "eta.stop=1.0000000000001e5", "--set", "eta.points=3", "--out", OUT], "eta.points",
     "a grid whose points are equal to 12 digits"),
    # issue 11: report and output files (report / render / VTK / mesh)
    ("report-row-f-cr-text", ["report", f"{OUT}-row-f_cr-str"], "row 1 has f_cr",
     "a result row with f_cr = \"abc\" (refused before any plot is rewritten)"),
    ("report-row-eta-null", ["report", f"{OUT}-row-eta-NoneType"], "row 1 has eta", "a result row with eta = null"),
    ("report-row-modes-text", ["report", f"{OUT}-row-modes-str"], "row 1 has modes", "a result row with modes = \"x\""),
    # issue 11: command-line options (buckle / winkler / cli)
    ("buckle-3d-meridian-option", ["buckle", "--model", "3d", "--eta", "1e5", "--level", "coarse", "--n-x", "10"],
     "n_x", "a harmonic-model mesh option with --model 3d (was silently ignored)"),
    ("option-abbreviation-et", ["buckle", "--et", "1e5"], "--eta", "--et for --eta: abbreviations are refused"),
    ("option-abbreviation-mode", ["buckle", "--eta", "1e5", "--mode", "3"], "--mode",
     "--mode for --modes: abbreviations are refused"),
    ("buckle-modes-above-rod-dofs", ["buckle", "--eta", "1e5", "--modes", "1000"], "modes",
     "more modes than the rod's free dofs (was silently capped at 96)"),
    ("buckle-modes-above-rod-dofs-3d", ["buckle", "--model", "3d", "--level", "coarse", "--eta", "1e5", "--modes",
                                        "500"], "modes", "3D: more modes than the rod's free dofs (before meshing)"),
    ("winkler-k-with-foundation", ["winkler", "--ends", "pinned", "--k", "1", "--foundation", "eq7"], "foundation",
     "--foundation with a constant --k (was silently ignored)"),
    ("winkler-k-with-outer", ["winkler", "--ends", "pinned", "--k", "1", "--outer", "free"], "outer",
     "--outer with a constant --k (was silently ignored)"),
    ("winkler-k-with-k-mode", ["winkler", "--ends", "pinned", "--k", "1", "--k-mode", "critical"], "k_mode",
     "--k-mode with a constant --k"),
    ("winkler-modes-one", ["winkler", "--ends", "pinned", "--k", "1", "--modes", "1"], "modes",
     "one mode (the message said 1..200)"),
    ("winkler-modes-above-cap", ["winkler", "--ends", "pinned", "--k", "1", "--modes", "201"], "modes",
     "201 modes (message and check agree on 2..200)"),
    ("quiet-and-verbose", ["-q", "winkler", "--ends", "pinned", "--k", "1", "-v"], "quiet", "-q and -v together"),
    # issue 11: derived quantities and resolution (config / resolution)
    ("rod-modulus-overflows-json", ["buckle", "--rod-youngs-modulus-pa", "1e308", "--rod-radius-m", "0.009",
     "--matrix-radius-m", "0.01", "--eta", "2e4", "--json"], "rod_youngs_modulus_pa",
     "E_r I_r ~ 5e299 N m^2: K_n in N/m^2 overflowed to Infinity in the JSON"),
    ("rod-modulus-subnormal-em-zero", ["buckle", "--rod-youngs-modulus-pa", "1e-310", "--matrix-youngs-modulus-pa",
     "0"], "rod_youngs_modulus_pa", "subnormal E_r: E_r I_r underflows to 0 (was a ZeroDivisionError)"),
    ("rod-modulus-subnormal", ["buckle", "--rod-youngs-modulus-pa", "1e-310", "--eta", "1e3"],
     "rod_youngs_modulus_pa", "subnormal E_r (printed E_m = 0 Pa and a 0 N load)"),
    ("winkler-rod-modulus-overflows", ["winkler", "--ends", "pinned", "--eta", "1e3", "--rod-youngs-modulus-pa",
     "1e300", "--json"], "rod_youngs_modulus_pa", "Winkler with an E_r whose SI scales overflow"),
    ("matrix-modulus-subnormal", ["buckle", "--matrix-youngs-modulus-pa", "1e-310"], "matrix_youngs_modulus_pa",
     "subnormal E_m (eta underflows)"),
    ("matrix-modulus-eta-too-large", ["buckle", "--matrix-youngs-modulus-pa", "1e300"],
     "matrix_youngs_modulus_pa", "E_m whose eta exceeds 1e12 (the message named eta)"),
    ("length-overflows", ["buckle", "--eta", "1", "--length-m", "1e40", "--rod-radius-m", "1e36",
     "--matrix-radius-m", "1e37"], "rod_radius_m", "lengths whose fourth powers overflow"),
    # issue 13: post-buckling (postbuckle)
    ("pb-negative-strain", ["postbuckle", "--k", "100", "--strain", "-0.01"], "strain", "negative end shortening"),
    ("pb-strain-too-large", ["postbuckle", "--k", "100", "--strain", "0.5"], "strain",
     "strain beyond the model's 0.3"),
    ("pb-report-beyond-strain", ["postbuckle", "--k", "100", "--report-strains", "0.03,0.08"], "report_strains",
     "a report strain beyond --strain"),
    ("pb-report-not-numbers", ["postbuckle", "--k", "100", "--report-strains", "3%"], "report_strains",
     "report strains that are not numbers"),
    ("pb-unknown-foundation", ["postbuckle", "--k", "100", "--foundation", "winkler"], "foundation",
     "unknown foundation"),
    ("pb-k-with-matrix-foundation", ["postbuckle", "--k", "100", "--foundation", "eq7"], "eta",
     "a spring constant for a matrix foundation"),
    ("pb-eta-with-springs", ["postbuckle", "--eta", "1e5", "--foundation", "radial-springs"], "k",
     "eta for the radial springs"),
    ("pb-seeds-zero", ["postbuckle", "--k", "100", "--seeds", "0"], "seeds", "no seeds"),
    ("pb-too-few-elements", ["postbuckle", "--k", "100", "--elements", "4"], "elements", "4 rod elements"),
    ("pb-zero-imperfection", ["postbuckle", "--k", "100", "--imperfection-amplitude", "0"],
     "imperfection_amplitude", "a perfect rod (it would never leave the straight state by itself)"),
    ("pb-out-without-study", ["postbuckle", "--k", "100", "--out", OUT], "out", "--out without --study"),
    ("pb-study-no-points", ["postbuckle", "--study", "pb_no_points.toml", "--out", OUT], "points",
     "a study without [points]"),
    ("pb-study-bad-strain", ["postbuckle", "--study", "pb_bad_strain.toml", "--out", OUT], "strain",
     "a study strain beyond 0.3"),
    ("pb-study-paper-column", ["postbuckle", "--study", "pb_paper_column.toml", "--out", OUT],
     "points.paper_b_over_a", "a reference column of the wrong length"),
    ("pb-study-unknown-key", ["postbuckle", "--study", "pb_unknown_key.toml", "--out", OUT], "postbuckle.strains",
     "a misspelt settings key"),
    ("pb-axial-matrix-with-springs", ["postbuckle", "--k", "100", "--axial", "matrix"], "axial",
     "a matrix axial foundation on radial springs (no eta)"),
    ("pb-axial-k-with-matrix", ["postbuckle", "--eta", "1e5", "--axial-k", "10"], "axial_k",
     "axial springs on a matrix foundation"),
    ("pb-unknown-axial", ["postbuckle", "--k", "100", "--axial", "bonded"], "axial", "unknown axial choice"),
    ("pb-torsion-with-springs", ["postbuckle", "--k", "100", "--torsion", "matrix"], "torsion",
     "matrix torsion on radial springs (no eta)"),
    # issues 14 and 16: accuracy on request, the solid-rod reference
    ("accuracy-out-of-range", ["buckle", "--eta", "1e5", "--accuracy", "0.5"], "accuracy", "a 50 % request"),
    ("accuracy-3d-unreachable", ["buckle", "--eta", "1e5", "--rod-offset-m", "0.0025", "--accuracy", "1e-5"],
     "accuracy", "a 3D scene's request beyond the mesh budget"),
    ("accuracy-with-line", ["buckle", "--eta", "1e5", "--model", "3d", "--coupling", "line", "--accuracy", "1e-3"],
     "accuracy", "--accuracy with the line coupling (no convergence to estimate)"),
    ("accuracy-with-mesh", ["buckle", "--eta", "1e5", "--accuracy", "1e-3", "--n-x", "40"], "accuracy",
     "--accuracy with an explicit mesh"),
    ("solid-3d-rods", ["buckle", "--eta", "1e5", "--model", "3d", "--coupling", "solid",
                       "--rod-positions-m=-0.002,0;0.002,0"], "rod_positions_m", "the 3D solid rod with several rods"),
    ("solid-3d-budget", ["buckle", "--eta", "1e5", "--model", "3d", "--coupling", "solid", "--n-x", "4000"], "level",
     "a 3D solid-rod mesh beyond the dof budget"),
    ("solid-rod-theory", ["buckle", "--eta", "1e5", "--coupling", "solid", "--rod-theory", "timoshenko"],
     "rod_theory", "a beam theory for the solid rod"),
    ("solid-3d-bare", ["buckle", "--eta", "0", "--model", "3d", "--coupling", "solid"], "eta",
     "the 3D solid rod at eta = 0 (the pencil needs a matrix)"),
    ("solid-with-vtk", ["buckle", "--eta", "1e5", "--coupling", "solid", "--vtk", OUT], "vtk",
     "--vtk with the solid-rod reference"),
    # issue 15: the linear solver
    ("unknown-linear-solver", ["buckle", "--eta", "1e5", "--linear-solver", "superlu"], "linear_solver",
     "an unknown linear solver"),
    ("zero-threads", ["buckle", "--eta", "1e5", "--threads", "0"], "threads", "no threads"),
    # issue 16: scenes without axisymmetry
    ("offset-negative", ["buckle", "--eta", "1e5", "--rod-offset-m=-0.001"], "rod_offset_m", "a negative offset"),
    ("offset-outside", ["buckle", "--eta", "1e5", "--rod-offset-m", "0.0099"], "rod_offset_m",
     "a rod reaching out of the matrix"),
    ("offset-axisym", ["buckle", "--eta", "1e5", "--rod-offset-m", "0.002"], "rod_offset_m",
     "an off-axis rod in the harmonic model"),
    ("offset-line", ["buckle", "--eta", "1e5", "--model", "3d", "--coupling", "line", "--rod-offset-m", "0.002"],
     "coupling", "the line coupling in an off-axis scene"),
    ("unknown-matrix-shape", ["buckle", "--eta", "1e5", "--matrix-shape", "prism"], "matrix_shape",
     "an unknown matrix shape"),
    ("block-width-on-cylinder", ["buckle", "--eta", "1e5", "--block-half-width-m", "0.02"], "block_half_width_m",
     "a block width for a cylinder"),
    ("block-axisym", ["buckle", "--eta", "1e5", "--matrix-shape", "block"], "matrix_shape",
     "a block in the harmonic model"),
    ("rod-positions-syntax", ["buckle", "--eta", "1e5", "--rod-positions-m", "0.001"], "rod_positions_m",
     "rod positions without a z"),
    ("rods-overlap", ["buckle", "--eta", "1e5", "--model", "3d", "--rod-positions-m=0,0;0.0001,0"],
     "rod_positions_m", "two rods that overlap"),
    ("rod-outside", ["buckle", "--eta", "1e5", "--model", "3d", "--rod-positions-m=0.0099,0"], "rod_positions_m",
     "a rod outside the matrix"),
    ("rods-axisym", ["buckle", "--eta", "1e5", "--rod-positions-m=-0.002,0;0.002,0"], "rod_positions_m",
     "several rods in the harmonic model"),
    ("rods-and-offset", ["buckle", "--eta", "1e5", "--model", "3d", "--rod-positions-m=0.002,0", "--rod-offset-m",
                         "0.001"], "rod_offset_m", "an offset with rod positions"),
    ("scene-study-axisym", ["sweep", "--study", "paper_fe", "--set", "matrix.rod_offset_m=0.002", "--out", OUT],
     "case.0.model", "an off-axis study with the harmonic model"),
    # issue 15: the mirror symmetry of the 3D model
    ("symmetry-unknown", ["buckle", "--eta", "1e5", "--model", "3d", "--symmetry", "half"], "symmetry",
     "an unknown symmetry choice"),
    ("symmetry-axisym", ["buckle", "--eta", "1e5", "--symmetry", "off"], "symmetry",
     "--symmetry for the harmonic model"),
    ("ring-syntax", ["buckle", "--eta", "1e5", "--model", "3d", "--rod-ring-m", "3"], "rod_ring_m",
     "a ring without a radius"),
    ("ring-too-many", ["buckle", "--eta", "1e5", "--model", "3d", "--rod-ring-m", "9,0.002"], "rod_ring_m",
     "a ring of more rods than the model takes"),
    ("ring-and-positions", ["buckle", "--eta", "1e5", "--model", "3d", "--rod-ring-m", "3,0.002",
                            "--rod-positions-m=0,0"], "rod_ring_m", "a ring and explicit positions"),
    # issue 16: scene studies (a case's scene table)
    ("scene-unknown-key", ["sweep", "--study", "scene_offset", "--set", "case.1.scene={foo=1}", "--out", OUT],
     "case.1.scene.foo", "an unknown scene key"),
    ("scene-ring-too-many", ["sweep", "--study", "scene_offset", "--set",
                             "case.1.scene={ring={rods=9,radius_m=0.001}}", "--out", OUT], "case.1.scene.ring.rods",
     "a ring of more rods than the model takes"),
    ("scene-on-harmonic-case", ["sweep", "--study", "scene_offset", "--set", "case.0.scene={rod_offset_m=0.001}",
                                "--out", OUT], "case.0.model", "a scene on a harmonic case"),
    ("scene-offset-outside", ["sweep", "--study", "scene_offset", "--set", "case.1.scene={rod_offset_m=0.0099}",
                              "--out", OUT], "case.1.scene.rod_offset_m", "a case's rod reaching out of the matrix"),
    # issue 16: a rod shorter than the matrix (the solid-rod harmonic model)
    ("short-rod-surface", ["buckle", "--eta", "1e5", "--matrix-length-m", "0.15"], "matrix_length_m",
     "a short rod without --coupling solid"),
    ("short-rod-3d", ["buckle", "--eta", "1e5", "--model", "3d", "--rod-start-m", "0.01"], "rod_start_m",
     "a short rod without --coupling solid (3D)"),
    ("short-rod-3d-budget", ["buckle", "--eta", "1e5", "--model", "3d", "--coupling", "solid", "--matrix-length-m",
                             "0.15", "--n-x", "4000"], "level", "a 3D short-rod mesh beyond the dof budget"),
    ("short-rod-theory", ["buckle", "--eta", "1e5", "--coupling", "solid", "--matrix-length-m", "0.15",
                          "--rod-theory", "timoshenko"], "rod_theory", "a beam theory for the short rod"),
    ("short-rod-too-long", ["buckle", "--eta", "1e5", "--coupling", "solid", "--matrix-length-m", "0.05"],
     "matrix_length_m", "a matrix shorter than the rod"),
    ("short-rod-outside", ["buckle", "--eta", "1e5", "--coupling", "solid", "--matrix-length-m", "0.15",
                           "--rod-start-m", "0.1"], "rod_start_m", "a rod end beyond the matrix"),
    ("short-rod-free-platens", ["buckle", "--eta", "1e5", "--coupling", "solid", "--matrix-length-m", "0.15",
                                "--matrix-ends", "free"], "matrix_ends", "free platens load nothing"),
    ("short-rod-bare", ["buckle", "--eta", "0", "--coupling", "solid", "--matrix-length-m", "0.15"], "eta",
     "a bare rod loaded through no matrix"),
    ("short-rod-end-size", ["buckle", "--eta", "1e5", "--coupling", "solid", "--matrix-length-m", "0.15",
                            "--rod-end-size-over-a=-1"], "rod_end_size_over_a", "a negative end element"),
    ("short-rod-accuracy", ["buckle", "--eta", "1e5", "--coupling", "solid", "--matrix-length-m", "0.15",
                            "--accuracy", "1e-3"], "accuracy", "--accuracy for a short rod"),
    # issues 14 and 16: accuracy and short rods in studies (tests/test_studies_accuracy.py, _short_rod.py)
    ("study-accuracy-range", ["sweep", "--study", "paper_fe", "--set", "case.0.accuracy=0.5", "--out", OUT],
     "case.0.accuracy", "a case accuracy outside [1e-5, 0.05]"),
    ("study-accuracy-and-mesh", ["sweep", "--study", "paper_fe", "--set", "case.0.accuracy=1e-3", "--set",
                                 "case.0.mesh=fine", "--out", OUT], "case.0.mesh", "a mesh level with accuracy"),
    ("study-accuracy-and-theory", ["sweep", "--study", "paper_fe", "--set", "case.0.accuracy=1e-3", "--set",
                                   "case.0.rod_theory=timoshenko", "--out", OUT], "case.0.rod_theory",
     "a rod theory with accuracy (the choice picks it)"),
    ("study-accuracy-short-rod", ["sweep", "--study", "short_rod", "--set", "case.0.accuracy=1e-3", "--out", OUT],
     "case.0.accuracy", "accuracy for a short rod (no a-priori estimate)"),
    ("study-accuracy-unreachable", ["sweep", "--study", "scene_offset", "--set", "case.2.accuracy=1e-5", "--out",
                                    OUT], "case.2.accuracy", "a 3D accuracy finer than the scene's finest mesh"),
    ("study-short-rod-surface", ["sweep", "--study", "paper_fe", "--set", "case.0.matrix_length_m=0.12", "--out",
                                 OUT], "case.0.matrix_length_m", "a short rod without coupling solid"),
    ("study-solid-winkler", ["sweep", "--study", "paper_fe", "--set", "case.2.coupling=solid", "--out", OUT],
     "case.2.coupling", "the solid-rod coupling on a Winkler case"),
    ("study-short-rod-outside", ["sweep", "--study", "short_rod", "--set", "case.0.rod_start_m=0.05", "--out",
                                 OUT], "case.0.rod_start_m", "a rod end beyond the matrix"),
    ("study-short-rod-too-long", ["sweep", "--study", "short_rod", "--set", "case.0.matrix_length_m=0.05",
                                  "--out", OUT], "case.0.matrix_length_m", "a matrix shorter than the rod"),
    ("study-short-rod-free-platens", ["sweep", "--study", "short_rod", "--set", "case.0.matrix_ends=free",
                                      "--out", OUT], "case.0.matrix_ends", "free platens load nothing"),
    ("study-short-rod-bare", ["sweep", "--study", "short_rod", "--set", "case.0.eta_values=[0.0]", "--out", OUT],
     "case.0.eta_values", "a bare rod loaded through no matrix"),
    ("study-short-rod-end-size", ["sweep", "--study", "short_rod", "--set", "case.0.rod_end_size_over_a=-1",
                                  "--out", OUT], "case.0.rod_end_size_over_a", "a negative end element"),
]


def _prepare(tmp_path: Path, argv):
    """Concrete argv, cwd and the output path that must stay empty."""
    (tmp_path / "a_file").write_text("not a directory\n")
    for name, text in STUDY_FILES.items():
        (tmp_path / name).write_bytes(text if isinstance(text, bytes) else text.encode())
    for name, files in RUN_DIRS.items():
        (tmp_path / name).mkdir(exist_ok=True)
        for file, text in files.items():
            (tmp_path / name / file).write_text(text)
    out = tmp_path / OUT
    concrete = []
    for arg in argv:
        arg = arg.replace(FILE, str(tmp_path / "a_file"))
        if arg == OUT or arg.startswith(OUT + "/"):
            arg = str(tmp_path / arg)
        elif arg.startswith(OUT + "-"):
            arg = str(tmp_path / arg)
        concrete.append(arg)
    if "winkler-plot" in argv:
        out.mkdir()  # the plot needs an existing directory: it must stay empty
    return concrete, out


def run_cli(tmp_path: Path, argv):
    concrete, out = _prepare(tmp_path, argv)
    proc = subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", *concrete], capture_output=True, text=True,
                          cwd=tmp_path, timeout=300)
    return proc, out


def written_files(tmp_path: Path, out: Path) -> list[str]:
    """Anything the command left behind: in its output directory, or new files in the case directory."""
    left = [str(p) for p in out.rglob("*")] if out.exists() else []
    for name, files in RUN_DIRS.items():
        left += [str(p) for p in (tmp_path / name).iterdir() if p.name not in files]
    expected = {"a_file", OUT, *RUN_DIRS, *STUDY_FILES}
    left += [str(p) for p in tmp_path.iterdir() if p.name not in expected]
    return left


@pytest.fixture(scope="module")
def cli_results(tmp_path_factory):
    """Every CLI case run once, four at a time (each is a separate, mostly idle Python start-up)."""
    from concurrent.futures import ThreadPoolExecutor

    def one(case):
        tmp = tmp_path_factory.mktemp(case[0])
        proc, out = run_cli(tmp, case[1])
        return case[0], (tmp, proc, out)

    tmp_path_factory.getbasetemp()  # create the base directory once, before the threads race to do it
    with ThreadPoolExecutor(max_workers=4) as pool:
        return dict(pool.map(one, CLI_CASES))


@pytest.mark.parametrize("case_id,argv,parameter,what", CLI_CASES, ids=[c[0] for c in CLI_CASES])
def test_cli_refuses_bad_input(cli_results, case_id, argv, parameter, what):
    tmp_path, proc, out = cli_results[case_id]
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    assert proc.stdout == "", proc.stdout
    assert "Traceback" not in proc.stderr, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1, proc.stderr
    assert proc.stderr.strip() == errors[0], proc.stderr  # the message is all of stderr (no usage block)
    assert parameter in errors[0], (parameter, errors[0])
    assert "warning" not in proc.stderr.lower(), proc.stderr
    assert written_files(tmp_path, out) == []


def test_catalogue_is_distinct():
    assert len({c[0] for c in CLI_CASES}) == len(CLI_CASES)
    assert len({tuple(c[1]) for c in CLI_CASES}) == len(CLI_CASES)


# ------------------------------------------------------------------------------------------- API
def _api_cases():
    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.config import MatrixSpec, RodSpec
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
    from fem_rodmatrix.solve.case import BucklingCase, SolverSpec
    from fem_rodmatrix.solve.resolution import check_formulation, check_resolution
    from fem_rodmatrix.study import CaseSpec, EtaGrid, apply_overrides, study_from_document

    return [
        ("RodSpec-modulus-negative", lambda: RodSpec(youngs_modulus_pa=-1.0), "rod_youngs_modulus_pa"),
        ("RodSpec-radius-string", lambda: RodSpec(radius_m="1e-4"), "rod_radius_m"),
        ("RodSpec-length-inf", lambda: RodSpec(length_m=float("inf")), "length_m"),
        ("MatrixSpec-poisson-half", lambda: MatrixSpec(poisson=0.5), "matrix_poisson"),
        ("MatrixSpec-poisson-bool", lambda: MatrixSpec(poisson=True), "matrix_poisson"),
        ("BucklingCase-a-not-below-R", lambda: BucklingCase(eta=1.0, rod=RodSpec(radius_m=0.01)), "rod_radius_m"),
        ("BucklingCase-eta-text", lambda: BucklingCase(eta="1e5"), "eta"),
        ("BucklingCase-outer-unknown", lambda: BucklingCase(eta=1.0, outer="glued"), "outer"),
        ("SolverSpec-method", lambda: SolverSpec(method="lanczos"), "solver"),
        ("MeridianMeshSpec-n-r", lambda: MeridianMeshSpec(n_r=1), "n_r"),
        ("MeridianMeshSpec-too-many-cells", lambda: MeridianMeshSpec(n_x=2048, n_r=1024).counts(0.097), "n_x"),
        ("EtaGrid-reversed", lambda: EtaGrid(start=2e5, stop=1e5), "eta.stop"),
        ("EtaGrid-spacing", lambda: EtaGrid(spacing="cubic"), "eta.spacing"),
        ("CaseSpec-model", lambda: CaseSpec(model="abaqus"), "case.model"),
        ("study-unknown-top-key", lambda: study_from_document({"solver": {}}, "x"), "study file.solver"),
        ("study-override-index", lambda: apply_overrides({"case": [{}]}, ["case.3.mesh=coarse"]), "--set"),
        ("winkler-ends", lambda: winkler_spectrum(1e5, "free", RodSpec(), MatrixSpec()), "ends"),
        ("formulation-locking", lambda: check_formulation("displacement", 0.4999), "formulation"),
        ("resolution-refused", lambda: check_resolution([1 / 48], [33]), "rod_element_size_m"),
    ]


API_CASES = 19  # the entries of _api_cases(); a test below keeps the two in step


@pytest.mark.parametrize("index", range(API_CASES))
def test_api_refuses_bad_input(index):
    from fem_rodmatrix.errors import ParameterError

    name, call, parameter = _api_cases()[index]
    with pytest.raises(ParameterError) as info:
        call()
    assert info.value.parameter == parameter, (name, str(info.value))
    assert parameter in str(info.value)


def test_every_api_case_is_run():
    """The parametrisation above is by index (the calls import dolfinx lazily): a case appended to
    _api_cases() without raising API_CASES would never run."""
    assert len(_api_cases()) == API_CASES


def test_axisym_model_refuses_displacement_form_near_incompressible():
    from fem_rodmatrix.config import MatrixSpec
    from fem_rodmatrix.errors import ParameterError
    from fem_rodmatrix.fem.axisym import AxisymModel
    from fem_rodmatrix.solve.case import BucklingCase

    case = BucklingCase(eta=1e5, matrix=MatrixSpec(poisson=0.4999))
    with pytest.raises(ParameterError) as info:
        AxisymModel(case, formulation="displacement")
    assert info.value.parameter == "formulation" and "mixed" in info.value.allowed


# ------------------------------------------------------------------------------------ markdown
def markdown(tmp_root: Path) -> str:
    """The catalogue as a Markdown table, with the message each input gets today."""
    rows = ["| # | input | what is wrong | parameter named | message (stderr) |", "|---|---|---|---|---|"]
    for i, (case_id, argv, parameter, what) in enumerate(CLI_CASES, 1):
        tmp = tmp_root / case_id
        tmp.mkdir(parents=True)
        proc, _ = run_cli(tmp, argv)
        line = next((x for x in proc.stderr.splitlines() if "error:" in x), "(none)")
        line = line.replace(str(tmp) + "/", "").replace(str(tmp), ".").replace("|", "\\|")
        shown = " ".join(a if " " not in a else repr(a) for a in argv).replace("|", "\\|")
        rows.append(f"| {i} | `fem-rodmatrix {shown}` | {what} | `{parameter}` | {line} (exit {proc.returncode}) |")
    from fem_rodmatrix.errors import ParameterError

    api = ["| # | call | parameter | message |", "|---|---|---|---|"]
    for i, (name, call, parameter) in enumerate(_api_cases(), 1):
        try:
            call()
            message = "(accepted!)"
        except ParameterError as exc:
            message = str(exc).replace("|", "\\|")
        api.append(f"| {i} | `{name}` | `{parameter}` | {message} |")
    return "\n".join(rows), "\n".join(api)


if __name__ == "__main__":
    import argparse
    import tempfile

    p = argparse.ArgumentParser(description="write the bad-input catalogue as Markdown")
    p.add_argument("--markdown", required=True)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cli, api = markdown(Path(tmp))
    head = Path(args.markdown).read_text().split("<!-- catalogue -->")[0] if Path(args.markdown).exists() else ""
    Path(args.markdown).write_text(head + "<!-- catalogue -->\n\n## Command line\n\n" + cli
                                   + "\n\n## API (`ParameterError.parameter`)\n\n" + api + "\n")
    print(json.dumps({"cli": len(CLI_CASES), "api": len(_api_cases())}))
