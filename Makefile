# Shortcuts. ./dev builds the virtual environments (bpy 4.2 LTS and 5.3); these targets use them.
#   make report        the accuracy-against-cost sweep (scripts/report.py): out/report/
#   make report-quick  the same, a few levels, no EEVEE (under a minute)
#   make demo          ./dev demo
#   make test          ./dev test (ARGS="-k report" passes arguments to pytest)
PY ?= .venv-4.2.23/bin/python
REPORT_ARGS ?=

.PHONY: report report-quick demo test

report:
	@test -x $(PY) || { echo "make: $(PY) is missing: run ./dev demo first (it creates it)" >&2; exit 1; }
	$(PY) scripts/report.py --eevee $(REPORT_ARGS)

report-quick:
	@test -x $(PY) || { echo "make: $(PY) is missing: run ./dev demo first (it creates it)" >&2; exit 1; }
	$(PY) scripts/report.py --quick $(REPORT_ARGS)

demo:
	./dev demo

test:
	./dev test $(ARGS)
