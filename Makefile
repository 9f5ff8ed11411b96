# One-command set-up, run and test. Every target is idempotent.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
APT_PACKAGES := python3-dolfinx-real python3-petsc4py-real python3-slepc4py-real python3-gmsh \
                python3-meshio python3-venv python3-scipy python3-matplotlib python3-pip \
                python3-h5py python3-pandas mpi-default-bin libopenblas0-pthread
STAMP_APT := $(VENV)/.apt-done
STAMP_PIP := $(VENV)/.pip-done
export PIP_CONSTRAINT := $(CURDIR)/constraints.txt
# OpenBLAS (libopenblas0-pthread) makes the MUMPS factorisations ~3.5x faster than Debian's reference
# BLAS (3D coarse surface mesh: 17.6 s -> 5.0 s, same f_cr to 1e-13); one thread per MPI rank.
export OMP_NUM_THREADS ?= 1
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: setup run test test-all test-blas bench clean-meshes peer-elastica

setup: $(STAMP_PIP)

$(STAMP_APT):
	@if /usr/bin/python3 -c "import dolfinx, petsc4py, slepc4py, gmsh, meshio, scipy, matplotlib, pandas" 2>/dev/null \
	    && command -v mpirun >/dev/null && dpkg -s libopenblas0-pthread >/dev/null 2>&1; then \
	  echo "Debian packages already present"; \
	else \
	  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q $(APT_PACKAGES); \
	fi
	@test -x $(PY) || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	@touch $@

$(STAMP_PIP): $(STAMP_APT) pyproject.toml constraints.txt
	$(PY) -m pip install -q --disable-pip-version-check -e '.[dev]'
	@# PARDISO (pypardiso + MKL wheels, ~0.7 GB) where it installs; MUMPS, the default solver, needs nothing
	@$(PY) -m pip install -q --disable-pip-version-check --only-binary=:all: -e '.[pardiso]' \
	  || echo "PARDISO (pypardiso/MKL) did not install: only MUMPS (the default linear solver) is available"
	@$(PY) -c "import numpy, scipy; assert numpy.__file__.startswith('/usr/'), numpy.__file__; assert scipy.__file__.startswith('/usr/'), scipy.__file__"
	@touch $@

run: setup
	$(PY) -m fem_rodmatrix.cli sweep --study paper_fe --out runs/paper_fe

test: setup
	$(PY) -m pytest -q

test-all: setup
	$(PY) -m pytest -q -m ""

# The fast tier under four BLAS set-ups (OpenBLAS as installed, forced to the SandyBridge and Haswell
# kernels, and Debian's reference BLAS/LAPACK), recording every tolerance's margin (tools/tolaudit.py);
# tools/audit_report.py then lists the comparisons whose round-off comes near their tolerance.
REF_BLAS := /usr/lib/x86_64-linux-gnu/blas:/usr/lib/x86_64-linux-gnu/lapack
test-blas: setup
	@mkdir -p audit && rm -f audit/tolaudit_*.jsonl
	TOLAUDIT_OUT=audit/tolaudit_default.jsonl PYTHONPATH=tools $(PY) -m pytest -q -p tolaudit
	TOLAUDIT_OUT=audit/tolaudit_SandyBridge.jsonl OPENBLAS_CORETYPE=SandyBridge PYTHONPATH=tools $(PY) -m pytest -q -p tolaudit
	TOLAUDIT_OUT=audit/tolaudit_Haswell.jsonl OPENBLAS_CORETYPE=Haswell PYTHONPATH=tools $(PY) -m pytest -q -p tolaudit
	TOLAUDIT_OUT=audit/tolaudit_refblas.jsonl LD_LIBRARY_PATH=$(REF_BLAS) PYTHONPATH=tools $(PY) -m pytest -q -p tolaudit
	$(PY) tools/audit_report.py default SandyBridge Haswell refblas

bench: setup
	$(PY) benchmarks/run_all.py

# PyElastica peer for the post-buckling comparison (benchmarks/bench_pyelastica.py) in its own venv:
# it takes numba and numpy 2.x from PyPI, while the .venv keeps Debian's numpy 1.24 (constraints.txt, cleared here).
PEER_VENV := peers/elastica-venv
peer-elastica: $(PEER_VENV)/.pip-done

$(PEER_VENV)/.pip-done:
	@test -x $(PEER_VENV)/bin/python || python3 -m venv $(PEER_VENV)
	PIP_CONSTRAINT= $(PEER_VENV)/bin/python -m pip install -q --disable-pip-version-check 'pyelastica==1.0.0'
	@$(PEER_VENV)/bin/python -c "import elastica, numpy; print('pyelastica peer ready, numpy', numpy.__version__)"
	@touch $@

clean-meshes:
	rm -f meshes/*.msh meshes/*.xdmf meshes/*.h5 meshes/*.vtu meshes/*.json
