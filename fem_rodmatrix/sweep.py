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

Under ``mpirun -n N`` rank 0 alone does all of the above; the cases of models that run on one rank
(harmonic, Winkler) are dealt to the ranks, each rank preparing and solving its own and sending its
rows to rank 0, while a 3D case is computed by all ranks together (:mod:`fem_rodmatrix.sweep_ranks`).
Rows are the same numbers as a serial run's; the journal's order is the order they arrived in, the
tables are in the study's order.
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
from .sweep_ranks import Dealer, FollowerExit, Ranks, exit_status, work_for_root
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
    both limits): the Winkler cases themselves and the reference columns of every case; and an
    ``accuracy`` the chooser cannot meet (:func:`fem_rodmatrix.backends.case_accuracy_choice`)."""
    for index, case in enumerate(study.cases):
        backends.case_accuracy_choice(study, case)  # a request the chooser refuses (case.N.accuracy)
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
            "mesh_level": None if winkler or case.accuracy is not None else case.mesh,
            **({"accuracy": case.accuracy} if case.accuracy is not None else {})}


def _make_row(study: StudySpec, case, ends: str, eta: float, prepared) -> dict:
    """One sweep row: the result schema's per-point fields (``BucklingResult.point_fields``: its
    ``wall_time_s`` is this point's solve, ``prepare_time_s`` the preparation the case's points
    share) with the study context and the analytic reference columns."""
    fields = prepared.point_fields(eta, ends)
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


def showcase_modes(prepared, case, targets: list[tuple], log=console.info, root: bool = True, later=None) -> None:
    """VTK + PNG renders of the two lowest modes of ``case`` at each (ends, eta, directory) of
    ``targets`` (:func:`missing_showcases`); ``.complete`` marks a directory done. Under MPI every
    rank writes its part of the VTK, rank 0 renders: at once, or, given ``later`` (a spread phase's
    :meth:`_Renders.submit`), by handing it the render to run while rank 0 works on."""
    for ends, eta, directory in targets:
        if root:
            directory.mkdir(parents=True, exist_ok=True)
        titles = prepared.write_vtk(directory, eta, ends)
        models.restore_sigint()
        if not root:
            continue
        if later is None:
            _render_showcase(case, directory, ends, eta, titles, log)
        else:
            later(lambda d=directory, e=ends, x=eta, t=titles: _render_showcase(case, d, e, x, t, log))


def _render_showcase(case, directory: Path, ends: str, eta: float, titles: list, log) -> None:
    """The PNG renders of a showcase directory (a child process), then its ``.complete`` marker."""
    from .post.render import render_modes_isolated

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
    rank 0 alone writes; harmonic and Winkler cases are spread over the ranks, 3D cases computed by
    all ranks together (:mod:`fem_rodmatrix.sweep_ranks`)."""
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
    """Compute the missing points (appending to ``rows``), then the tables. Serially case by case;
    under mpirun the cases of models that run on one rank are spread over the ranks
    (:func:`_spread_cases`), the others computed by all ranks together, case by case, first."""
    total = len(study.ends) * sum(len(study.eta_values(c)) for c in study.cases)
    saver = _Saver(study, out_dir, rows, total, ranks.root)
    spread = [] if ranks.comm is None else [i for i, c in enumerate(study.cases)
                                            if backends.runs_on_one_rank(c.model)]
    try:
        for row in rows if ranks.root else ():
            _warn_row(row)
        for index, case in enumerate(study.cases):
            if index not in spread:
                _run_case(study, case, out_dir, saver, log, vtk, ranks)
        if spread:
            _spread_cases(study, spread, out_dir, saver, log, vtk, ranks)
    except KeyboardInterrupt:
        if not ranks.root:
            raise FollowerExit(130) from None
        saver.finish()  # the rows still queued are computed: save them
        _save_tables(study, rows, out_dir)
        interrupted = SweepInterrupted(len(rows), total)
        console.notice(str(interrupted))
        raise interrupted from None
    except BaseException as exc:
        if ranks.root:
            saver.finish()
            _save_tables(study, rows, out_dir)
            if isinstance(exc, (OutputError, OSError)):  # rank 0's own file work: the others compute on
                ranks.abort_followers(exc)
        raise
    finally:
        saver.close()
    if ranks.root:
        write_tables(study_order(study, rows), out_dir)


class _Saver:
    """What becomes of a computed row. On rank 0: the journal first (a point counts as saved once
    its journal line is), then ``rows``, its warnings, a progress line and the tables at most every
    ``TABLE_INTERVAL_S``; on another rank (computing a case together with rank 0) only ``rows``.
    In a spread phase rank 0 saves in a thread (:meth:`in_background`)."""

    def __init__(self, study: StudySpec, out_dir: Path, rows: list[dict], total: int, root: bool):
        self.study, self.out_dir, self.rows = study, out_dir, rows
        self.journal = Journal(output_path(out_dir, JOURNAL_FILE)) if root else None
        self.progress, self.tables_at = console.Progress(total, len(rows)), time.monotonic()
        self.queue, self.thread, self.failure = None, None, None

    def in_background(self) -> None:
        """From now on :meth:`add` queues the row and returns at once: a thread saves it, waiting
        for each journal ``fsync`` (~4 ms on this machine, a sixth of a harmonic point) while rank 0
        computes and deals on. :meth:`flush` waits until every queued row is saved."""
        import queue
        import threading

        self.queue = queue.Queue()
        self.thread = threading.Thread(target=self._drain, name="journal", daemon=True)
        self.thread.start()

    def add(self, row: dict) -> None:
        if self.queue is None:
            self._save(row)
            return
        self._raise_failure()
        self.queue.put(row)

    def flush(self) -> None:
        """Wait until every queued row is saved; raise a failed save (a full disk) here."""
        if self.queue is not None:
            self.queue.join()
            self._raise_failure()

    def finish(self) -> None:
        """Save what is queued (unless a save failed) and end the thread (again: nothing to do)."""
        if self.thread is not None:
            self.queue.put(None)
            self.thread.join()
            self.queue = self.thread = None

    def _drain(self) -> None:
        while True:
            row = self.queue.get()
            try:
                if row is None:
                    return
                if self.failure is None:
                    self._save(row)
            except BaseException as exc:  # raised on rank 0's main thread by add or flush
                self.failure = exc
            finally:
                self.queue.task_done()

    def _raise_failure(self) -> None:
        if self.failure is not None:
            raise self.failure

    def _save(self, row: dict) -> None:
        if self.journal is None:
            self.rows.append(row)
            return
        self.journal.append(row)
        self.rows.append(row)
        _warn_row(row)
        self.progress.step(f"{row['label']:<34} {row['ends']:<8} eta={row['eta']:10.4g}  f_cr={_show(row['f_cr'])}  "
                           f"n_cr={row['critical_n'] or 0:<3d} df/f={_show(row['delta_f_over_f_cr'])}")
        if time.monotonic() - self.tables_at > TABLE_INTERVAL_S:
            write_tables(study_order(self.study, self.rows), self.out_dir)
            self.tables_at = time.monotonic()

    def close(self) -> None:
        self.finish()
        if self.journal is not None:
            self.journal.close()


def _pending(study: StudySpec, case, ends, rows: list[dict]) -> list[tuple[str, float]]:
    """The (ends, eta) points of ``case`` for the rod ends ``ends`` that no row holds yet."""
    done = {r["point_id"] for r in rows}
    return [(e, float(x)) for e in ends for x in study.eta_values(case) if point_id(study, case, e, x) not in done]


def _run_case(study: StudySpec, case, out_dir: Path, saver: _Saver, log, vtk: bool, ranks: Ranks) -> None:
    """One case by every rank together (serially: the one rank): one preparation, its missing
    points, then its missing mode shapes (re-preparing the case only if they need it)."""
    pending = _pending(study, case, study.ends, saver.rows)
    prepared = _prepare(study, case, log) if pending else None
    for ends, eta in pending:
        saver.add(_make_row(study, case, ends, eta, prepared))
    if vtk and backends.case_writes_mode_shapes(case):
        missing = ranks.from_root(lambda: missing_showcases(case, saver.rows, out_dir))
        if missing:
            showcase_modes(prepared or _prepare(study, case, log), case, missing, log, ranks.root)


def study_order(study: StudySpec, rows: list[dict]) -> list[dict]:
    """``rows`` in the study's order (case, rod end, eta), whatever order they were computed in."""
    order = {point_id(study, c, e, x): k for k, (c, e, x) in enumerate(
        (c, e, x) for c in study.cases for e in study.ends for x in study.eta_values(c))}
    return sorted(rows, key=lambda r: order.get(r["point_id"], len(order)))


# ------------------------------------------------------------------ cases spread over the ranks
#: rough cost of a harmonic case on this machine (s): preparation and one point per mesh level
#: (measured 2026-12: 0.15 / 1.0 / 4.5 s and 5 / 11 / 18 ms); a Winkler point ~5 ms, no preparation.
#: Only the order of the tasks depends on it (largest first), never a result.
_PREPARE_S = {"coarse": 0.15, "default": 1.0, "fine": 4.5}
_POINT_S = {"coarse": 0.005, "default": 0.011, "fine": 0.018}


def _task_cost_s(case, points: int) -> float:
    if case.model == "winkler":
        return 0.005 * points
    return _PREPARE_S[case.mesh] + _POINT_S[case.mesh] * points


def spread_tasks(study: StudySpec, cases: list[int], rows: list[dict], ranks: int) -> list[tuple]:
    """The tasks of the spread cases (indices ``cases``), largest estimated cost first: ``(case
    index, rod ends)``, one per case with missing points (one preparation serves both rod ends), or,
    with fewer such cases than ``ranks``, one per case and rod end (a second preparation buys a rank
    that would idle)."""
    tasks = [(index, tuple(e for e in study.ends if _pending(study, study.cases[index], (e,), rows)))
             for index in cases]
    tasks = [task for task in tasks if task[1]]
    if len(tasks) < ranks:
        tasks = [(index, (e,)) for index, ends in tasks for e in ends]

    def cost(task):
        return _task_cost_s(study.cases[task[0]], len(_pending(study, study.cases[task[0]], task[1], rows)))

    return sorted(tasks, key=cost, reverse=True)


def _spread_cases(study: StudySpec, cases: list[int], out_dir: Path, saver: _Saver, log, vtk: bool,
                  ranks: Ranks) -> None:
    """The cases ``cases`` (models that run on one rank) spread over the ranks: rank 0 deals the
    tasks of :func:`spread_tasks` and works on some itself, each other rank prepares and solves the
    ones it is dealt and sends every row to rank 0 as it is made (:mod:`fem_rodmatrix.sweep_ranks`);
    rank 0 journals each row on arrival and writes a case's mode shapes once all its rows are in."""
    if any(models.model_entry(study.cases[i].model).finite_element for i in cases):
        # PetscInitialize (at the first import of petsc4py.PETSc) is collective on COMM_WORLD: a rank
        # whose tasks never import it would leave the others waiting there for ever
        import petsc4py.PETSc  # noqa: F401
    comm = ranks.comm.Dup()  # the dealing has its own message space
    tasks = spread_tasks(study, cases, saver.rows, comm.size)
    if ranks.root:
        _RootSpread(study, cases, out_dir, saver, log, vtk).run(comm, tasks, ranks)
    else:
        resumed = list(saver.rows)  # what rank 0 found: the same pending points as there
        work_for_root(comm, lambda task, send, check: _work_on(study, task, resumed, send, check))
    every = comm.bcast(saver.rows if ranks.root else None, root=0)  # every rank returns every row
    if not ranks.root:
        saver.rows[:] = every
    comm.Free()


def _work_on(study: StudySpec, task: tuple, rows: list[dict], send, check) -> None:
    """A rank > 0: prepare the task's case and send rank 0 a row per missing point."""
    index, ends = task
    case = study.cases[index]
    pending = _pending(study, case, ends, rows)
    prepared = _prepare(study, case, lambda text: send(("log", text)))
    for e, eta in pending:
        check()
        send(("row", _make_row(study, case, e, eta, prepared)))


class _Renders:
    """Rank 0's renders in a spread phase, in threads: a render is a child process (~4 s of CPU,
    most of a coarse or default harmonic case's cost), so a thread waits for it while rank 0 computes
    and deals on; at most ``at_once`` run together (the number of ranks: on one machine, as many
    cores as the sweep was given). A failed render is raised on rank 0 at the next :meth:`check` or
    :meth:`wait`."""

    def __init__(self, at_once: int):
        from concurrent.futures import ThreadPoolExecutor

        self.pool = ThreadPoolExecutor(max_workers=max(1, at_once), thread_name_prefix="render")
        self.futures = []

    def submit(self, job) -> None:
        self.futures.append(self.pool.submit(job))

    def check(self) -> None:
        """Raise the failure of a finished render (and forget the finished ones)."""
        for future in [f for f in self.futures if f.done()]:
            self.futures.remove(future)
            future.result()

    def wait(self) -> None:
        """Wait for every render; raise the first failure."""
        for future in self.futures:
            future.result()
        self.pool.shutdown()

    def drop(self) -> None:
        """On the way out of a failed sweep: cancel the renders not started, wait for the running one
        (its directory stays without ``.complete``: rendered again on resume)."""
        self.pool.shutdown(wait=True, cancel_futures=True)


class _RootSpread:
    """Rank 0 in a spread phase: its own tasks, the rows the others send (journalled at once, via
    the :class:`_Saver`), and the mode shapes of each case once all its rows are in (with the
    preparation it kept when the case's last task was its own, else preparing the case again)."""

    def __init__(self, study: StudySpec, cases: list[int], out_dir: Path, saver: _Saver, log, vtk: bool):
        self.study, self.out_dir, self.saver, self.log = study, out_dir, saver, log
        self.shaped = {i for i in cases if vtk and backends.case_writes_mode_shapes(study.cases[i])}
        self.left = {}  # case index -> tasks not done
        #: cases whose mode shapes are due (all rows in): at first those with no missing point
        self.showcases = [i for i in sorted(self.shaped)
                          if not _pending(study, study.cases[i], study.ends, saver.rows)]
        self.kept = None  # (case index, prepared) of rank 0's last own task
        self.renders = None  # made by run: one render per rank at a time

    def run(self, comm, tasks: list[tuple], ranks: Ranks) -> None:
        for index, _ in tasks:
            self.left[index] = self.left.get(index, 0) + 1
        dealer = Dealer(comm, tasks, self._message)
        self.renders = _Renders(comm.size)
        self.saver.in_background()
        try:
            while True:
                dealer.poll()
                self.renders.check()
                if self.showcases:
                    self._showcase(self.showcases.pop(0))
                elif (task := dealer.take()) is not None:
                    self._own(task, dealer.poll)
                elif dealer.busy:
                    dealer.poll(block=True)
                else:
                    break
            self.renders.wait()
            self.saver.flush()
            dealer.finish()
        except BaseException as exc:
            dealer.stop(exit_status(exc))
            ranks.followers_stopped = True
            self.renders.drop()
            raise

    def _message(self, rank: int, message: tuple) -> None:
        kind = message[0]
        if kind == "row":
            self.saver.add(message[1])
        elif kind == "log":
            self.log(f"rank {rank}: {message[1]}")
        elif kind == "done":
            self._task_done(message[1][0])

    def _task_done(self, index: int) -> None:
        self.left[index] -= 1
        if self.left[index] == 0 and index in self.shaped:
            self.showcases.append(index)

    def _own(self, task: tuple, poll) -> None:
        index, ends = task
        case = self.study.cases[index]
        pending = _pending(self.study, case, ends, self.saver.rows)
        self.kept = None  # one preparation held at a time
        prepared = _prepare(self.study, case, self.log)
        for e, eta in pending:
            self.saver.add(_make_row(self.study, case, e, eta, prepared))
            poll()
        self.kept = (index, prepared)
        self._task_done(index)

    def _showcase(self, index: int) -> None:
        case = self.study.cases[index]
        self.saver.flush()  # every row of the case in ``rows``
        missing = missing_showcases(case, self.saver.rows, self.out_dir)
        if missing:
            kept = self.kept[1] if self.kept is not None and self.kept[0] == index else None
            showcase_modes(kept or _prepare(self.study, case, self.log), case, missing, self.log,
                           later=self.renders.submit)
        if self.kept is not None and self.kept[0] == index:
            self.kept = None


def _save_tables(study: StudySpec, rows: list[dict], out_dir: Path) -> None:
    """The tables of what is saved, on the way out of a failed sweep (a second failure is dropped)."""
    try:
        write_tables(study_order(study, rows), out_dir)
    except (OSError, OutputError, KeyboardInterrupt):
        pass


def _prepare(study: StudySpec, case, log):
    t0 = time.perf_counter()
    prepared = backends.prepare(study, case)
    log(f"prepared {case.label}: {prepared.dofs} dofs in {time.perf_counter() - t0:.2f} s")
    if getattr(prepared, "choice", None) is not None:
        log(f"{case.label}: {prepared.choice.summary()}")
    return prepared
