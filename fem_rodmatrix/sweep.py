"""Resumable eta sweeps: one ``prepare`` (factorisation) per case, one cheap ``solve(eta, ends)``
per point, each finished point appended to the journal at once.

Run directory (``--out``, default ``runs/STUDY``; nothing is written outside it but the shared mesh
cache, :mod:`fem_rodmatrix.mesh.cache`):

* ``study.json``: the resolved study; ``versions.json``: package versions;
* ``results.jsonl``: the journal, one checksummed row per finished point (:mod:`fem_rodmatrix.journal`);
* ``results.json``, ``results.csv``, ``modes.csv``: the tables (:mod:`fem_rodmatrix.sweep_tables`),
  rebuilt from the rows at the end, on an interruption and at most every ``TABLE_INTERVAL_S``;
* ``vtk/LABEL/ENDS_etaETA/``: VTK + PNG renders of the two lowest modes of each FE case at its
  smallest Delta f/f_cr, with ``.complete`` written when all of them are;
* ``sweep.log``: every progress and warning line, time-stamped; ``.lock`` while a sweep runs;
  ``results.rejected.jsonl``: journal lines refused on resume; ``superseded/TIME/``: what ``--force``
  moved aside.

Rules: one sweep per directory at a time (``flock`` on ``.lock``; a second one is refused naming the
holder's PID). A directory is resumed only if its ``study.json`` equals the resolved study (else
refused naming the first differences, or with ``force`` the old outputs are moved to
``superseded/``: rows of two studies never mix). On resume, finished points (by ``point_id``) are
kept, bad journal lines are named and their points recomputed, and missing mode-shape outputs are
made (re-preparing only the cases that lack them). Every file is written atomically; an OSError (a
full disk) is one line naming the file. At most ``study.MAX_POINTS`` points per sweep. Ctrl-C saves
the tables and says how to resume (:class:`SweepInterrupted`).
"""

from __future__ import annotations

import json
import re
import time
from contextlib import ExitStack
from pathlib import Path

from . import backends, console, models
from .analytic.foundation import k_from_eta
from .analytic.reference import winkler_spectrum
from .atomic import OutputError
from .errors import FULL_OR_BROKEN_ERRNOS, ParameterError
from .journal import REJECTED_FILE, Journal, describe_bad, read_journal, repair
from .result import SCHEMA_VERSION, with_null_warning
from .rundir import JOURNAL_FILE, STUDY_FILE, check_same_study, locked, output_path, set_aside, write_atomic
from .study import StudySpec, point_id
from .sweep_ranks import FollowerExit, Ranks
from .sweep_tables import CSV_MODES, ROW_DOC, write_tables  # noqa: F401  (re-exported)
from .versions import software_versions

TABLE_INTERVAL_S = 60.0  # the tables are rebuilt at most this often while a sweep runs
COMPLETE_MARKER = ".complete"


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep, after the tables of the saved points were written."""

    def __init__(self, saved: int, total: int):
        super().__init__(f"interrupted: {saved} of {total} points saved; run the same command to resume")
        self.saved, self.total = saved, total


def read_rows(out_dir) -> list[dict]:
    """The intact rows of a run directory's journal."""
    return read_journal(Path(out_dir) / JOURNAL_FILE).rows


def _show(value) -> str:
    return "   (none)" if value is None else f"{value:9.5g}"


def _winkler_columns(study: StudySpec, ends: str, eta: float, case) -> dict:
    """Winkler (eq 7 per mode) and the exact sliding-end reference beside each FE point."""
    cols, matrix = {}, study.matrix_for(case)
    spectrum, _ = winkler_spectrum(eta, ends, study.rod, matrix, "eq7", "free", "per-mode", 4)
    cols.update(winkler_eq7_f_cr=spectrum.f_cr, winkler_eq7_delta_f_over_f_cr=spectrum.delta_f_over_f_cr,
                winkler_eq7_critical_n=spectrum.critical_n)
    outer = case.outer if case.outer in ("free", "sleeve") else None
    if outer is not None:
        exact, _ = winkler_spectrum(eta, ends, study.rod, matrix, "exact-finite", outer, "per-mode", 4)
        cols.update(exact_sliding_f_cr=exact.f_cr, exact_sliding_delta_f_over_f_cr=exact.delta_f_over_f_cr,
                    exact_sliding_critical_n=exact.critical_n)
    return cols


def check_points(study: StudySpec) -> None:
    """Refuse, before anything is written, a case whose largest eta the analytic spectra cannot
    reach (term count, critical half-wave count; they grow with eta, and the pinned spectrum carries
    both limits): the Winkler cases themselves and the reference columns of every case."""
    for index, case in enumerate(study.cases):
        eta = float(max(study.eta_values(case)))
        try:
            _winkler_columns(study, "pinned", eta, case)
            if case.model == "winkler":
                backends.winkler_case_spectrum(study, case, eta, "pinned")
        except ParameterError as exc:
            if exc.parameter != "eta":
                raise
            name = f"case.{index}.eta_values" if case.eta_values is not None else "eta.stop"
            raise ParameterError(name, eta, f"{exc.allowed} ({case.label})") from None


def _settings_columns(case) -> dict:
    """The case's settings as row columns; None where the model has no such setting."""
    winkler = case.model == "winkler"
    exact = winkler and case.foundation == "exact-finite"
    return {"model": case.model, "coupling": None if winkler else case.coupling,
            "outer": case.outer if (exact or not winkler) else None,
            "matrix_ends": case.matrix_ends if (exact or not winkler) else None,
            "mesh_level": None if winkler else case.mesh}


def _make_row(study: StudySpec, case, ends: str, eta: float, prepared) -> dict:
    """One sweep row: the result schema's per-point fields (``BucklingResult.point_fields``: its
    ``wall_time_s`` is this point's solve, ``prepare_time_s`` the preparation the case's points
    share) with the study context and the analytic reference columns."""
    result = prepared.solve(eta, ends)
    fields = result.point_fields()
    n_cr = int(fields["critical_n"] or 0)
    matrix = study.matrix_for(case)
    row = {
        "schema_version": SCHEMA_VERSION, "point_id": point_id(study, case, ends, eta), "study": study.name,
        "label": case.label, **fields, **_settings_columns(case), "eta": eta,
        "matrix_radius_m": matrix.radius_m,
        "k_eq7": float(k_from_eta(eta, n_cr, study.rod, matrix, "eq7")) if n_cr else None,
        **_winkler_columns(study, ends, eta, case),
    }
    if row["delta_f_over_f_cr"] is None:
        row["warnings"] = row["warnings"] + ["fewer than two local modes found: Delta f/f_cr undefined"]
    return with_null_warning(row)


def _warn_row(row: dict) -> None:
    """A row's warnings on stderr, each kind once per case (numbers do not make a new kind)."""
    where = f"first at {row['ends']}, eta = {row['eta']:.4g}; every point in results.csv"
    for text in row.get("warnings") or ():
        console.warn(f"{row['label']}: {text} ({where})", key=(row["label"], re.sub(r"\d[\d.eE+-]*", "#", text)))
    if row.get("global_critical"):
        console.warn(f"{row['label']}: a global (column) mode is critical ({where}); f_cr and Delta f/f_cr "
                     "are over local modes", key=(row["label"], "global critical"))


# --------------------------------------------------------------------------------- mode shapes
def _showcases(case, rows: list[dict], out_dir: Path) -> list[tuple]:
    """(ends, eta, directory) of the renders ``case`` should have: per rod end, the eta where
    Delta f/f_cr is smallest (the likeliest coil)."""
    targets = []
    for ends in ("pinned", "clamped"):
        mine = [r for r in rows if r["label"] == case.label and r["ends"] == ends
                and r["delta_f_over_f_cr"] is not None]
        if mine:
            best = min(mine, key=lambda r: r["delta_f_over_f_cr"])
            directory = output_path(out_dir, "vtk", case.label, f"{ends}_eta{best['eta']:.6g}")
            targets.append((ends, best["eta"], directory))
    return targets


def missing_showcases(case, rows: list[dict], out_dir) -> list[tuple]:
    """The showcases of ``case`` not completely written yet (no ``.complete`` marker)."""
    return [t for t in _showcases(case, rows, Path(out_dir)) if not (t[2] / COMPLETE_MARKER).exists()]


def showcase_modes(prepared, case, targets: list[tuple], log=console.info, root: bool = True) -> None:
    """VTK + PNG renders of the two lowest modes of ``case`` at each (ends, eta, directory) of
    ``targets`` (:func:`missing_showcases`); ``.complete`` marks a directory done. Under MPI every
    rank writes its part of the VTK, rank 0 renders."""
    from .post.render import render_modes_isolated

    for ends, eta, directory in targets:
        if root:
            directory.mkdir(parents=True, exist_ok=True)
        titles = prepared.write_vtk(directory, eta, ends)
        models.restore_sigint()
        if not root:
            continue
        # the render's own heading gives f, n, kind, eta and the rod ends of each mode: name the case only
        render_modes_isolated(directory, 2, [case.label] * len(titles))
        names = sorted(p.name for p in directory.iterdir() if not p.name.startswith("."))
        write_atomic(directory / COMPLETE_MARKER, json.dumps({"files": names}) + "\n")
        log(f"wrote VTK and renders of {case.label} ({ends}, eta = {eta:.4g}; {'; '.join(titles)}) to {directory}")


# ------------------------------------------------------------------------------- run directory
def _make_directory(out_dir: Path) -> None:
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        if exc.errno in FULL_OR_BROKEN_ERRNOS:
            raise OutputError(out_dir, exc) from None
        raise ParameterError("--out", str(out_dir), f"a writable directory ({exc.strerror})") from None


def _resume(study: StudySpec, out_dir: Path, log) -> list[dict]:
    """The journal's intact rows of this study; bad lines named, set aside and recomputed."""
    ids = {point_id(study, c, e, x) for c in study.cases for e in study.ends for x in study.eta_values(c)}
    path = output_path(out_dir, JOURNAL_FILE)
    state = read_journal(path, ids)
    if state.bad:
        console.warn(f"{path}: {describe_bad(state)}; moved to {REJECTED_FILE}, their points are recomputed")
    if state.truncated:
        log(f"{path}: cut off a truncated last line (an interrupted write); its point is recomputed")
    repair(out_dir, state)
    if state.rows:
        log(f"resuming: {len(state.rows)} of {len(ids)} points already in {path}")
    return state.rows


def run_sweep(study: StudySpec, out_dir, log=None, vtk: bool = True, force: bool = False) -> list[dict]:
    """Run (or resume) every (case, ends, eta) point of ``study`` in ``out_dir``; returns all rows.
    ``force``: move a previous study's outputs to ``superseded/`` and start afresh. Under mpirun
    every rank computes, rank 0 writes (:mod:`fem_rodmatrix.sweep_ranks`)."""
    log = log or console.info
    out_dir = Path(out_dir)
    check_points(study)
    ranks = Ranks()
    with ExitStack() as held:
        rows = ranks.from_root(lambda: _open_run_directory(study, out_dir, force, log, held))
        _run_points(study, out_dir, rows, log if ranks.root else _silent, vtk, ranks)
    return rows


def _open_run_directory(study: StudySpec, out_dir: Path, force: bool, log, held: ExitStack) -> list[dict]:
    """Check, lock (held until ``held`` closes) and prepare ``out_dir``; returns its finished rows."""
    resolved = study.resolved()
    if out_dir.is_dir():
        check_same_study(out_dir, resolved, force)  # refused before anything is written
    _make_directory(out_dir)
    held.enter_context(locked(out_dir))
    if check_same_study(out_dir, resolved, force):  # again under the lock
        log(f"moved the previous results to {set_aside(out_dir)}")
    console.attach_log_file(output_path(out_dir, "sweep.log"))
    held.callback(console.detach_log_file)
    write_atomic(output_path(out_dir, STUDY_FILE), json.dumps(resolved, indent=1))
    write_atomic(output_path(out_dir, "versions.json"), json.dumps(software_versions(), indent=1))
    return _resume(study, out_dir, log)


def _silent(*_):
    pass


def _run_points(study: StudySpec, out_dir: Path, rows: list[dict], log, vtk: bool, ranks: Ranks) -> None:
    """Compute the missing points case by case (appending to ``rows``), then the tables."""
    total = len(study.ends) * sum(len(study.eta_values(c)) for c in study.cases)
    journal = Journal(output_path(out_dir, JOURNAL_FILE)) if ranks.root else None
    progress, tables_at = console.Progress(total, len(rows)), time.monotonic()
    try:
        for row in rows if ranks.root else ():
            _warn_row(row)
        for case in study.cases:
            done = {r["point_id"] for r in rows}
            pending = [(e, float(x)) for e in study.ends for x in study.eta_values(case)
                       if point_id(study, case, e, x) not in done]
            prepared = _prepare(study, case, log) if pending else None
            for ends, eta in pending:
                row = _make_row(study, case, ends, eta, prepared)
                if not ranks.root:
                    rows.append(row)
                    continue
                journal.append(row)  # first: a point counts as saved once its journal line is
                rows.append(row)
                _warn_row(row)
                progress.step(f"{case.label:<34} {ends:<8} eta={eta:10.4g}  f_cr={_show(row['f_cr'])}  "
                              f"n_cr={row['critical_n'] or 0:<3d} df/f={_show(row['delta_f_over_f_cr'])}")
                if time.monotonic() - tables_at > TABLE_INTERVAL_S:
                    write_tables(rows, out_dir)
                    tables_at = time.monotonic()
            if vtk and backends.writes_mode_shapes(case.model):
                missing = ranks.from_root(lambda: missing_showcases(case, rows, out_dir))
                if missing:
                    showcase_modes(prepared or _prepare(study, case, log), case, missing, log, ranks.root)
            prepared = None  # free the factorisation before the next case
    except KeyboardInterrupt:
        if not ranks.root:
            raise FollowerExit(130) from None
        _save_tables(rows, out_dir)
        interrupted = SweepInterrupted(len(rows), total)
        console.notice(str(interrupted))
        raise interrupted from None
    except BaseException as exc:
        if ranks.root:
            _save_tables(rows, out_dir)
            if isinstance(exc, (OutputError, OSError)):  # rank 0's own file work: the others compute on
                ranks.abort_followers(exc)
        raise
    finally:
        if journal is not None:
            journal.close()
    if ranks.root:
        write_tables(rows, out_dir)


def _save_tables(rows: list[dict], out_dir: Path) -> None:
    """The tables of what is saved, on the way out of a failed sweep (a second failure is dropped)."""
    try:
        write_tables(rows, out_dir)
    except (OSError, OutputError, KeyboardInterrupt):
        pass


def _prepare(study: StudySpec, case, log):
    t0 = time.perf_counter()
    prepared = backends.prepare(study, case)
    log(f"prepared {case.label}: {prepared.dofs} dofs in {time.perf_counter() - t0:.2f} s")
    return prepared
