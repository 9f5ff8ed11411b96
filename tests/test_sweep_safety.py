"""Data safety of sweep directories (issue 11, sections 2, 4-6): one study per directory, one sweep at a
time, checksummed journal rows, atomic outputs and a clean error on a full disk, interruption, output
paths inside the run directory, outputs that pandas reads. All on the analytic ``winkler`` model."""

import csv
import dataclasses
import errno
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fem_rodmatrix import atomic, backends, console, journal, rundir, sweep_tables
from fem_rodmatrix.atomic import OutputError
from fem_rodmatrix.cli import main
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.study import load_study
from fem_rodmatrix.sweep import SweepInterrupted, read_rows, run_sweep

REPO = Path(__file__).resolve().parents[1]
TINY = ["eta.points=3"]  # template: 2 winkler cases x 2 ends x 3 eta = 12 points


def quiet(*_):
    pass


def listing(directory: Path) -> dict:
    """Every file below ``directory`` with its content (to prove nothing changed)."""
    return {str(p.relative_to(directory)): p.read_bytes() for p in sorted(directory.rglob("*")) if p.is_file()}


def cli(*argv, cwd=None):
    return subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", *argv], capture_output=True, text=True,
                          cwd=cwd or REPO, timeout=300, env={**os.environ, "OMP_NUM_THREADS": "1"})


# ---------------------------------------------------------------------------- one study per dir
def test_another_study_in_the_same_directory_is_refused_naming_the_difference(tmp_path):
    """Issue: `--set eta.points=3` then `--set matrix.radius_m=0.02` into D mixed 24 rows of R = 1 and 2 cm."""
    run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    before = listing(tmp_path)
    with pytest.raises(ParameterError) as info:
        run_sweep(load_study("template", [*TINY, "matrix.radius_m=0.02"]), tmp_path, log=quiet)
    assert info.value.parameter == "--out"
    assert "matrix.radius_m: 0.01 stored, 0.02 now" in str(info.value) and "--force" in str(info.value)
    assert listing(tmp_path) == before  # refused before anything was written
    with pytest.raises(ParameterError, match=r"eta.points: 3 stored, 4 now"):
        run_sweep(load_study("template", ["eta.points=4"]), tmp_path, log=quiet)
    with pytest.raises(ParameterError, match=r"case.1.foundation: \"exact-finite\" stored, \"eq8\" now"):
        run_sweep(load_study("template", [*TINY, "case.1.foundation=eq8"]), tmp_path, log=quiet)


def test_force_sets_the_old_study_aside_and_never_mixes_rows(tmp_path):
    old = run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    new = run_sweep(load_study("template", [*TINY, "matrix.radius_m=0.02"]), tmp_path, log=quiet, force=True)
    assert len(new) == len(old) == 12
    assert {r["matrix_radius_m"] for r in new} == {0.02}
    assert {r["matrix_radius_m"] for r in json.loads((tmp_path / "results.json").read_text())["rows"]} == {0.02}
    (aside,) = (tmp_path / "superseded").iterdir()  # the old study is kept, whole, beside it
    assert json.loads((aside / "study.json").read_text())["matrix"]["radius_m"] == 0.01
    assert len(read_rows(aside)) == 12 and {r["matrix_radius_m"] for r in read_rows(aside)} == {0.01}


def test_cli_refuses_another_study_with_one_line_and_force_runs(tmp_path):
    out = str(tmp_path / "D")
    assert cli("sweep", "--study", "template", "--set", "eta.points=2", "--out", out, "--no-report").returncode == 0
    proc = cli("sweep", "--study", "template", "--set", "eta.points=2", "--set", "matrix.radius_m=0.02", "--out", out)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "matrix.radius_m: 0.01 stored, 0.02 now" in proc.stderr, proc.stderr
    proc = cli("sweep", "--study", "template", "--set", "eta.points=2", "--set", "matrix.radius_m=0.02", "--out", out,
               "--force")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [f"report: {out}/report.md"]  # progress went to stderr
    assert "resum" not in proc.stderr and "[8/8]" in proc.stderr


def test_a_journal_without_its_study_is_refused(tmp_path):
    run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    (tmp_path / "study.json").unlink()
    with pytest.raises(ParameterError, match="which study its rows belong to is unknown"):
        run_sweep(load_study("template", TINY), tmp_path, log=quiet)


# ------------------------------------------------------------------------------------------ lock
def test_a_second_sweep_on_a_locked_directory_is_refused_naming_the_pid(tmp_path):
    with rundir.locked(tmp_path):
        assert (tmp_path / ".lock").read_text().strip() == str(os.getpid())
        with pytest.raises(ParameterError) as info:
            run_sweep(load_study("template", TINY), tmp_path, log=quiet)
        assert f"locked by PID {os.getpid()}" in str(info.value) and str(tmp_path) in str(info.value)
    assert not (tmp_path / ".lock").exists()  # released and removed
    assert len(run_sweep(load_study("template", TINY), tmp_path, log=quiet)) == 12


def test_cli_sweep_is_refused_while_another_process_holds_the_lock(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time; from fem_rodmatrix.rundir import locked\n"
                               "with locked(sys.argv[1]):\n print('held', flush=True); time.sleep(60)", str(tmp_path)],
                              stdout=subprocess.PIPE, text=True, cwd=REPO)
    try:
        assert holder.stdout.readline().strip() == "held"
        proc = cli("sweep", "--study", "template", "--set", "eta.points=2", "--out", str(tmp_path))
    finally:
        holder.kill()
        holder.wait()
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert f"locked by PID {holder.pid}" in proc.stderr and str(tmp_path) in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [".lock"]  # nothing else written


# ----------------------------------------------------------------------------------------- journal
@pytest.mark.parametrize("bad_line, reason", [
    ("garbage here", "not JSON"),
    ("123", "not a JSON object"),
    ('{"foo": 1}', "not a sweep row"),
])
def test_bad_journal_lines_are_named_and_their_points_recomputed(tmp_path, capsys, bad_line, reason):
    rows = run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    path = tmp_path / "results.jsonl"
    lines = path.read_text().splitlines()
    lines[4] = bad_line  # a point's row replaced by junk in the middle
    path.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    console.reset_warnings()
    again = run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    err = capsys.readouterr().err
    assert f"line 5 ({reason}" in err and "recomputed" in err
    assert sorted(r["point_id"] for r in again) == sorted(r["point_id"] for r in rows)
    assert {r["point_id"]: r["f_cr"] for r in again} == {r["point_id"]: r["f_cr"] for r in rows}
    assert (tmp_path / "results.rejected.jsonl").read_text() == bad_line + "\n"
    assert len(path.read_text().splitlines()) == 12  # the journal holds only intact rows now


def test_a_hand_edited_value_is_not_carried_into_the_results(tmp_path, capsys):
    """Issue: f_cr = 12345 typed into the journal went into results.json."""
    rows = run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    path = tmp_path / "results.jsonl"
    lines = path.read_text().splitlines()
    edited = json.loads(lines[2])
    edited["f_cr"] = 12345.0
    lines[2] = json.dumps(edited)
    path.write_text("\n".join(lines) + "\n")
    console.reset_warnings()
    again = run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    assert "line 3 (checksum mismatch" in capsys.readouterr().err
    stored = json.loads((tmp_path / "results.json").read_text())["rows"]
    assert 12345.0 not in {r["f_cr"] for r in stored}
    assert {r["point_id"]: r["f_cr"] for r in again} == {r["point_id"]: r["f_cr"] for r in rows}


def test_checksum_covers_every_field():
    from fem_rodmatrix.result import SCHEMA_VERSION

    row = {"schema_version": SCHEMA_VERSION, "point_id": "abc", "f_cr": 1.5, "modes": [{"n": 1, "f": 2.0}]}
    line = journal.seal(row)
    assert journal._problem(line, None) == (None, row)
    for edited in (line.replace("1.5", "1.6"), line.replace('"n": 1', '"n": 2'), line.replace("abc", "abd")):
        assert journal._problem(edited, None)[0].startswith("checksum mismatch")


def test_rows_of_an_older_result_schema_are_named_and_recomputed():
    """Schema 1 rows listed only the local modes under ``modes``: mixing them with schema 2 rows
    would change what the column means within one table."""
    old = {"point_id": "abc", "f_cr": 1.5, "modes": [{"n": 1, "f": 2.0}]}  # no schema_version: 1
    reason, row = journal._problem(journal.seal(old), None)
    assert reason.startswith("result schema 1") and row is None


# ------------------------------------------------------------------------------ atomic / full disk
def test_full_disk_while_writing_tables_is_one_error_naming_the_file_and_leaves_nothing_partial(tmp_path, monkeypatch):
    original = sweep_tables.json.dump

    def full(*args, **kwargs):
        original(*args, **kwargs)  # part of the file was written, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(sweep_tables.json, "dump", full)
    with pytest.raises(OutputError) as info:
        run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    message = str(info.value)
    assert "\n" not in message and str(tmp_path / "results.json") in message and "no space left" in message
    assert not list(tmp_path.rglob("*.part")) and not (tmp_path / "results.json").exists()
    assert len(read_rows(tmp_path)) == 12  # the journal is intact: a resume needs no recomputation
    monkeypatch.undo()
    calls = []
    monkeypatch.setattr(backends.SweepModel, "solve", lambda *a: calls.append(a) or pytest.fail("recomputed"))
    assert len(run_sweep(load_study("template", TINY), tmp_path, log=quiet)) == 12 and not calls


def test_full_disk_while_appending_to_the_journal_leaves_no_partial_line(tmp_path, monkeypatch):
    original = journal.os.fsync
    count = []

    def fsync(fd):
        count.append(os.readlink(f"/proc/self/fd/{fd}").endswith("results.jsonl"))
        if sum(count) == 3:  # the third journal row
            raise OSError(errno.ENOSPC, "No space left on device")
        original(fd)

    monkeypatch.setattr(journal.os, "fsync", fsync)
    with pytest.raises(OutputError, match="results.jsonl: no space left"):
        run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    assert len(read_rows(tmp_path)) == 2 and (tmp_path / "results.jsonl").read_text().endswith("\n")
    assert not list(tmp_path.rglob("*.part"))


def test_cli_full_disk_is_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sweep_tables.json, "dump", lambda *a, **k: (_ for _ in ()).throw(OSError(errno.ENOSPC, "x")))
    # exit 1: the input was fine, an output could not be written (2 is for invalid input)
    assert main(["sweep", "--study", "template", "--set", "eta.points=2", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("fem-rodmatrix sweep: error: cannot write ") and "results.json" in err[-1]


def test_atomic_write_replaces_whole_files_only(tmp_path):
    target = tmp_path / "x.json"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic.atomic_open(target) as handle:
            handle.write("new, half")
            raise RuntimeError("killed")
    assert target.read_text() == "old" and not (tmp_path / "x.json.part").exists()


# ------------------------------------------------------------------------------------- cost, cap
def test_tables_are_written_once_per_sweep_not_once_per_point(tmp_path, monkeypatch):
    from fem_rodmatrix import sweep

    writes = []
    monkeypatch.setattr(sweep, "write_tables", lambda rows, out: writes.append(len(rows)))
    run_sweep(load_study("template", ["eta.points=10"]), tmp_path, log=quiet)
    assert writes == [40]


# ---------------------------------------------------------------------------------- interruption
def test_ctrl_c_saves_the_tables_and_says_how_to_resume(tmp_path, monkeypatch, capsys):
    original = backends.SweepModel.solve
    calls = []

    def interrupted(self, eta, ends):
        calls.append(eta)
        if len(calls) == 6:
            raise KeyboardInterrupt
        return original(self, eta, ends)

    monkeypatch.setattr(backends.SweepModel, "solve", interrupted)
    assert main(["sweep", "--study", "template", "--set", "eta.points=3", "--out", str(tmp_path)]) == 130
    captured = capsys.readouterr()
    assert "interrupted: 5 of 12 points saved; run the same command to resume" in captured.err
    assert captured.out == ""
    assert len(json.loads((tmp_path / "results.json").read_text())["rows"]) == 5
    assert "interrupted: 5 of 12" in (tmp_path / "sweep.log").read_text()
    assert not (tmp_path / ".lock").exists()


@pytest.mark.parametrize("model, gmsh_loaded", [("3d", True), ("axisym", False)])
def test_gmsh_import_does_not_disable_ctrl_c(model, gmsh_loaded):
    """gmsh 4.8 sets SIGINT to SIG_DFL on import (Ctrl-C killed sweeps with exit 130 and no message):
    the model that meshes with gmsh loads it with the handler put back; the harmonic model, which
    meshes without gmsh, does not import it at all (0.1 s of every harmonic run)."""
    code = (f"import signal, sys; from fem_rodmatrix import models; models.model_entry({model!r}).load(); "
            "print('gmsh' in sys.modules, signal.getsignal(signal.SIGINT) is signal.default_int_handler)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert proc.stdout.split() == [str(gmsh_loaded), "True"], proc.stderr[-1000:]


def test_sigint_to_a_running_cli_sweep_exits_130_with_the_message(tmp_path):
    """A real SIGINT (as Ctrl-C sends) to a sweep whose points are slow."""
    code = ("import sys, time; from fem_rodmatrix import backends; orig = backends.SweepModel.solve\n"
            "def slow(self, eta, ends):\n    time.sleep(0.2); return orig(self, eta, ends)\n"
            "backends.SweepModel.solve = slow\n"
            "from fem_rodmatrix.cli import main; sys.exit(main(sys.argv[1:]))")
    proc = subprocess.Popen([sys.executable, "-c", code, "sweep", "--study", "template", "--set", "eta.points=10",
                             "--out", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=REPO)
    deadline = time.monotonic() + 60
    while len(read_rows(tmp_path)) < 3 and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(2)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err[-2000:]
    assert "Traceback" not in err and out == ""
    assert "points saved; run the same command to resume" in err.splitlines()[-1]
    saved = len(read_rows(tmp_path))
    assert f"interrupted: {saved} of 40 points saved" in err
    assert len(json.loads((tmp_path / "results.json").read_text())["rows"]) == saved


# --------------------------------------------------------------------------------------- outputs
def test_every_output_path_stays_inside_the_run_directory(tmp_path):
    inside = rundir.output_path(tmp_path, "vtk", "a-b", "pinned_eta1e+05")
    assert inside == tmp_path.resolve() / "vtk" / "a-b" / "pinned_eta1e+05"
    for parts in (("..", "x"), ("/etc", "passwd"), ("vtk", "../../x")):
        with pytest.raises(ParameterError, match="inside the run directory"):
            rundir.output_path(tmp_path, *parts)
    (tmp_path / "vtk").symlink_to(tmp_path.parent)  # a symlink out of the run directory is refused too
    with pytest.raises(ParameterError, match="inside the run directory"):
        rundir.output_path(tmp_path, "vtk", "label")


@pytest.mark.parametrize("name", ["a/b", "..", ".hidden", "-rf", "a\x00b", "tab\there", "", "x" * 101, "/abs", "a b"])
def test_unsafe_names_are_refused(name):
    with pytest.raises(ParameterError):
        rundir.safe_name("case.0.label", name)


def test_default_labels_are_safe_names():
    study = load_study("paper_fe", ["case.0.rod_element_size_m=1e-05", "case.0.matrix_radius_m=0.02"])
    assert study.cases[0].label == "axisym-sleeve-sliding-default-h1e-05-R0.02"


def test_modes_csv_is_one_row_per_point_and_mode_and_settings_columns_say_not_applicable(tmp_path):
    study = load_study("template", [*TINY, "case.outer=free", "case.modes=5"])
    rows = run_sweep(study, tmp_path, log=quiet)
    table = list(csv.DictReader(open(tmp_path / "modes.csv", newline="")))
    assert list(table[0])[:len(sweep_tables.MODE_COLUMNS)] == list(sweep_tables.MODE_COLUMNS)
    assert len(table) == sum(len(r["modes"]) for r in rows) == 12 * 5
    first = [t for t in table if t["point_id"] == rows[0]["point_id"]]
    assert [float(t["f"]) for t in first] == [m["f"] for m in rows[0]["modes"]]
    assert [int(t["mode_index"]) for t in first] == [1, 2, 3, 4, 5]
    eq7 = [r for r in rows if r["label"] == "winkler-eq7"]
    exact = [r for r in rows if r["label"] == "winkler-exact-finite"]
    assert all(r["mesh_level"] is None and r["coupling"] is None and r["outer"] is None for r in eq7)
    assert all(r["outer"] == "free" and r["mesh_level"] is None for r in exact)  # exact-finite: outer matters
    flat = list(csv.DictReader(open(tmp_path / "results.csv", newline="")))
    assert {r["mesh_level"] for r in flat} == {""} and {r["outer"] for r in flat} == {"", "free"}


def test_modes_csv_reads_with_pandas(tmp_path):
    pandas = pytest.importorskip("pandas")
    run_sweep(load_study("template", ["eta.points=2"]), tmp_path, log=quiet)
    frame = pandas.read_csv(tmp_path / "modes.csv")
    assert frame["f"].dtype.kind == "f" and frame["n"].dtype.kind == "i" and len(frame) == 8 * 6


def test_row_warnings_reach_stderr_once_per_case_and_the_log_file(tmp_path, monkeypatch, capsys):
    original = backends.SweepModel.solve

    def warned(self, eta, ends):
        return dataclasses.replace(original(self, eta, ends),
                                   warnings=(f"under-resolved: estimated f error {eta / 1e7:.3g}%",))

    monkeypatch.setattr(backends.SweepModel, "solve", warned)
    console.reset_warnings()
    run_sweep(load_study("template", TINY), tmp_path, log=quiet)
    lines = [line for line in capsys.readouterr().err.splitlines() if "warning:" in line]
    assert len(lines) == 2 and {line.split("warning: ")[1].split(":")[0] for line in lines} == {
        "winkler-eq7", "winkler-exact-finite"}
    assert sum("warning:" in line for line in (tmp_path / "sweep.log").read_text().splitlines()) == 2


def test_resume_completes_missing_mode_shapes_preparing_only_cases_that_lack_them(tmp_path, monkeypatch):
    """Issue: a resumed sweep never re-rendered cases whose points were all done (10 of 12 PNGs)."""
    prepared, written = [], []

    class Shapes(backends.SweepModel):
        def __init__(self, study, case):
            prepared.append(case.label)
            super().__init__(study, case)

        def write_vtk(self, directory, eta, ends):
            written.append((self.case.label, ends))
            (Path(directory) / "mode_00.vtk").write_text("vtk")
            return ["f = 1"]

    monkeypatch.setattr(backends, "SweepModel", Shapes)
    monkeypatch.setattr(backends, "writes_mode_shapes", lambda model: True)
    monkeypatch.setattr("fem_rodmatrix.post.render.render_modes_isolated", lambda d, n, t: [])
    study = load_study("template", TINY)
    run_sweep(study, tmp_path, log=quiet)
    assert sorted(prepared) == ["winkler-eq7", "winkler-exact-finite"] and len(written) == 4
    markers = sorted(tmp_path.glob("vtk/*/*/.complete"))
    assert len(markers) == 4
    prepared.clear(), written.clear()
    run_sweep(study, tmp_path, log=quiet)
    assert prepared == [] and written == []  # complete: nothing prepared again
    markers[3].unlink()  # one render of one case lost (e.g. a full disk)
    run_sweep(study, tmp_path, log=quiet)
    assert prepared == [markers[3].parent.parent.name] and len(written) == 1


def test_interrupted_message_is_a_keyboard_interrupt():
    assert issubclass(SweepInterrupted, KeyboardInterrupt)


def test_sweep_piped_into_a_closed_reader_finishes_every_point(tmp_path):
    """Issue: progress on stdout made `sweep ... | head` end the sweep early (exit 0)."""
    proc = subprocess.Popen([sys.executable, "-m", "fem_rodmatrix.cli", "sweep", "--study", "template", "--set",
                             "eta.points=3", "--out", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            cwd=REPO)
    proc.stdout.close()  # `head` has gone away before the first line
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert len(read_rows(tmp_path)) == 12 and (tmp_path / "report.md").exists()
    assert "Traceback" not in err


def test_sweep_with_stdout_on_a_full_device_is_one_error_line(tmp_path):
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", "sweep", "--study", "template", "--set",
                               "eta.points=2", "--out", str(tmp_path)], stdout=full, stderr=subprocess.PIPE,
                              text=True, cwd=REPO, timeout=120)
    errors = [line for line in proc.stderr.splitlines() if "error" in line.lower()]
    assert proc.returncode == 1 and len(errors) == 1 and "standard output" in errors[0], proc.stderr[-1500:]
    assert "Traceback" not in proc.stderr and len(read_rows(tmp_path)) == 8


@pytest.mark.mpi
def test_mpirun_sweep_writes_each_point_once_from_rank_0_and_returns(tmp_path):
    """Under mpirun every rank computes; rank 0 alone locks and writes (rank 1 was refused by the lock)."""
    import shutil

    if shutil.which("mpirun") is None:
        pytest.fail("mpirun not found (mpi-default-bin is part of make setup)")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1")
    argv = ["mpirun", "-n", "2", sys.executable, "-m", "fem_rodmatrix.cli", "sweep", "--study", "template", "--set",
            "eta.points=2", "--out", str(tmp_path)]
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=REPO, env=env, timeout=240)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.splitlines() == [f"report: {tmp_path}/report.md"]
    assert len((tmp_path / "results.jsonl").read_text().splitlines()) == len(read_rows(tmp_path)) == 8
    assert proc.stderr.count("[8/8]") == 1  # progress from rank 0 only
    refused = subprocess.run([*argv, "--set", "matrix.radius_m=0.02"], capture_output=True, text=True, cwd=REPO,
                             env=env, timeout=240)
    assert refused.returncode == 2 and refused.stderr.count("error:") == 1, refused.stderr[-2000:]


@pytest.mark.parametrize("text, parameter", [
    ('[study]\nname = 1979-05-27T07:32:00Z\n[[case]]\nmodel = "winkler"\n', "study.name"),
    ('[[case]]\nmodel = "winkler"\nlabel = 1979-05-27\n', "case.0.label"),
    ('[[case]]\nmodel = "winkler"\nlabel = 5\n', "case.0.label"),
    ('[[case]]\nmodel = "winkler"\neta_values = [1979-05-27]\n', "case.0.eta_values"),
    ('[eta]\nstart = 07:32:00\n[[case]]\nmodel = "winkler"\n', "eta.start"),
    ('[rod]\nlength_m = 1979-05-27\n[[case]]\nmodel = "winkler"\n', "length_m"),
    ('[[case]]\nmodel = 1979-05-27\n', "case.0.model"),
    ('[study]\nends = [1979-05-27]\n[[case]]\nmodel = "winkler"\n', "study.ends"),
    ('[study]\ndescription = 3\n[[case]]\nmodel = "winkler"\n', "study.description"),
])
def test_toml_dates_and_wrong_types_in_a_study_file_are_one_line_errors(tmp_path, text, parameter):
    path = tmp_path / "typed.toml"
    path.write_text(text)
    for overrides in ([], ["eta.points=2"]):  # overrides copy the document (a JSON round trip crashed on dates)
        with pytest.raises(ParameterError) as info:
            load_study(str(path), overrides)
        assert info.value.parameter == parameter and "\n" not in str(info.value)
