# fdd developer commands. `make demo` and `make test` work on a fresh clone with Python 3.11.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
LOCK := requirements-lock.txt

.PHONY: install lock test lint format bench demo paper sensitivity realism generalisation alarms unknown-faults detectability extended tell randomised transfer report-png fault-figures realism-figures clean

install: $(STAMP)

# Every dependency at the version and hash of the lock (the versions the digests and the feature
# reference were recorded under), then fdd itself without dependencies, then its numba kernels
# compiled into their cache (about 20 s, once: src/fdd/precompile.py). Reinstall only when the
# lock or the project changes; otherwise this is instant.
$(STAMP): $(LOCK) pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes -r $(LOCK)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	$(BIN)/python -m fdd.precompile
	touch $(STAMP)

# Resolve the lock again for Python 3.11 on Linux x86_64 (whatever machine runs it), keeping every
# pin the lock has unless `UPGRADE=1` (all packages) or `UPGRADE='numpy mujoco==4.2.0'` (those).
# Run it after changing pyproject.toml's dependencies, or to upgrade; then `make install` and
# `python scripts/rerecord.py`, which says what the new versions do to the data (docs/dataset.md).
lock: install
	$(BIN)/uv pip compile pyproject.toml --extra dev --extra dask --generate-hashes \
	  --python-version 3.11 --python-platform x86_64-manylinux_2_28 --no-progress --quiet \
	  --custom-compile-command 'make lock' -o $(LOCK) \
	  $(if $(filter 1,$(UPGRADE)),--upgrade,$(foreach p,$(UPGRADE),--upgrade-package '$(p)'))

# pytest exits 5 when it collected no test: a suite that runs nothing is a failure. Two xdist
# workers, one a core (the demo fixtures are built once for both: tests/conftest.py);
# `make test PYTEST_ARGS=-n0` runs the suite in one process.
PYTEST_ARGS ?= -n 2
test: install
	@$(BIN)/python -m pytest $(PYTEST_ARGS); rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest ran no test" >&2; exit 1; fi; exit $$rc

lint: install
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: install
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: install
	$(BIN)/python benchmarks/run.py

# The whole pipeline on a tiny campaign (six classes x four 40 s runs): a few minutes.
demo: install
	$(BIN)/fdd simulate --campaign configs/campaigns/demo.yaml --out demo/raw
	$(BIN)/fdd info demo/raw --card
	$(BIN)/fdd features --data demo/raw --out demo/features/windows.parquet
	$(BIN)/fdd train --data demo/raw --features demo/features/windows.parquet --folds 3 --trials 3 --exp demo --artifacts demo/artifacts
	$(BIN)/fdd report --exp demo --artifacts demo/artifacts --out demo/report
	$(BIN)/fdd preview --fault imu_drift --duration 60 --out demo/preview.png
	@echo "demo report: demo/report/index.html"

# The paper's dataset (68 runs x 250 s), both protocols, all four models, 5 x 40 trials.
PAPER_DATA := data/paper/raw
PAPER_FEATURES := data/paper/features/windows-pure.parquet
# The paper's protocol keeps the paper's pure windows (configs/features.yaml's default,
# fault_active, is for a diagnoser on a robot: `make alarms`). So do the targets whose README
# tables compare with the paper (sensitivity, realism, generalisation).
PURE := --policy pure
# The feature families of the tables README reports for these targets, measured before the
# redundancy family existed (configs/train.yaml's default adds it): so a rerun reproduces them.
# `make detectability` measures what the redundancy family adds.
FIVE := --families lidar,pose,residual,temporal,map
TRAIN_PAPER := $(BIN)/fdd train --data $(PAPER_DATA) --features $(PAPER_FEATURES) --artifacts artifacts $(PURE) $(FIVE)
paper: install
	$(BIN)/fdd simulate --campaign configs/campaigns/paper.yaml --out $(PAPER_DATA)
	$(BIN)/fdd features --data $(PAPER_DATA) --out $(PAPER_FEATURES) $(PURE)
	$(TRAIN_PAPER) --campaign configs/campaigns/paper.yaml --protocol grouped --exp paper-grouped
	$(TRAIN_PAPER) --campaign configs/campaigns/paper.yaml --protocol paper --exp paper-paper
	$(BIN)/fdd report --exp paper-grouped
	$(BIN)/fdd report --exp paper-paper
	$(BIN)/fdd report --compare paper-grouped paper-paper --out reports/paper-protocols
	@echo "reports: reports/paper-grouped/index.html reports/paper-paper/index.html"

# Table V: XGBoost at 10, 5 and 2.5 cm offsets, grouped protocol, beside the 20 cm of
# paper-grouped (its XGBoost is trained here first when `make paper` has not run). The offset
# campaigns share every other run with the paper campaign, so they go into its folder.
OFFSETS := 10cm 5cm 2p5cm
sensitivity: install
	$(BIN)/fdd simulate --campaign configs/campaigns/paper.yaml --out $(PAPER_DATA)
	for o in $(OFFSETS); do $(BIN)/fdd simulate --campaign configs/campaigns/offset_$$o.yaml --out $(PAPER_DATA) || exit 1; done
	$(BIN)/fdd features --data $(PAPER_DATA) --out $(PAPER_FEATURES) $(PURE)
	test -f artifacts/paper-grouped/metrics.json || $(TRAIN_PAPER) --campaign configs/campaigns/paper.yaml --protocol grouped --models xgboost --exp paper-grouped
	for o in $(OFFSETS); do $(TRAIN_PAPER) --campaign configs/campaigns/offset_$$o.yaml --protocol grouped --models xgboost --exp offset-$$o-grouped || exit 1; done
	$(BIN)/fdd report --compare paper-grouped $(OFFSETS:%=offset-%-grouped) --out reports/sensitivity
	@echo "report: reports/sensitivity/index.html"

# The paper's results under realism (docs/realism.md): the paper campaign and the extended one
# as README's table has it (plus four physical faults, the IMU biases fused into the pose:
# extended_stretch_fused.yaml) under the stretch profile, grouped XGBoost on each, compared
# with the ideal world's paper-grouped (trained here first when `make paper` has not run), and
# each paper-campaign diagnoser evaluated on the other world's runs (`fdd evaluate`).
STRETCH_DATA := data/stretch/raw
STRETCH_FEATURES := data/stretch/features/windows-pure.parquet
TRAIN_STRETCH := $(BIN)/fdd train --data $(STRETCH_DATA) --features $(STRETCH_FEATURES) --artifacts artifacts --protocol grouped --models xgboost $(PURE) $(FIVE)
realism: install
	$(BIN)/fdd simulate --campaign configs/campaigns/paper_stretch.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd simulate --campaign configs/campaigns/extended_stretch_fused.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd info $(STRETCH_DATA)
	$(BIN)/fdd features --data $(STRETCH_DATA) --out $(STRETCH_FEATURES) $(PURE)
	$(TRAIN_STRETCH) --campaign configs/campaigns/paper_stretch.yaml --exp stretch-paper-grouped
	$(TRAIN_STRETCH) --campaign configs/campaigns/extended_stretch_fused.yaml --exp stretch-extended-grouped
	$(BIN)/fdd simulate --campaign configs/campaigns/paper.yaml --out $(PAPER_DATA)
	$(BIN)/fdd features --data $(PAPER_DATA) --out $(PAPER_FEATURES) $(PURE)
	test -f artifacts/paper-grouped/metrics.json || $(TRAIN_PAPER) --campaign configs/campaigns/paper.yaml --protocol grouped --models xgboost --exp paper-grouped
	$(BIN)/fdd evaluate --exp paper-grouped --data $(STRETCH_DATA) --features $(STRETCH_FEATURES) --campaign configs/campaigns/paper_stretch.yaml --name stretch-paper
	$(BIN)/fdd evaluate --exp stretch-paper-grouped --data $(PAPER_DATA) --features $(PAPER_FEATURES) --campaign configs/campaigns/paper.yaml --name ideal-paper
	$(BIN)/fdd report --exp paper-grouped
	$(BIN)/fdd report --exp stretch-paper-grouped
	$(BIN)/fdd report --exp stretch-extended-grouped
	$(BIN)/fdd report --compare paper-grouped paper-grouped@stretch-paper stretch-paper-grouped stretch-paper-grouped@ideal-paper stretch-extended-grouped --out reports/realism
	@echo "report: reports/realism/index.html"

# Does the diagnoser generalise? Four grouped XGBoost diagnosers (the paper campaign; the same
# in per-run rooms; faults of drawn sizes, which also learns the sizes; the paper campaign
# under the stretch profile), each scored with
# `fdd evaluate` on five shifted sets simulated in its own profile: fresh seeds, unseen
# layouts, unseen fault magnitudes, mid-run onsets and an hour of Normal (the last two over
# every window). scripts/generalisation.py writes the one table, reports/generalisation.md.
# Set: label:campaign:window policy. paper-grouped and stretch-paper-grouped are trained here
# when `make paper` / `make realism` have not made them.
GEN := data/gen
SHIFTS := fresh:paper_fresh:pure layouts:unseen_layouts:pure magnitudes:unseen_magnitudes:pure onsets:mid_run_onsets:last long:long_normal:last
generalisation: install
	$(BIN)/fdd simulate --campaign configs/campaigns/paper.yaml --out $(PAPER_DATA)
	$(BIN)/fdd features --data $(PAPER_DATA) --out $(PAPER_FEATURES) $(PURE)
	test -f artifacts/paper-grouped/metrics.json || $(TRAIN_PAPER) --campaign configs/campaigns/paper.yaml --protocol grouped --models xgboost --exp paper-grouped
	$(BIN)/fdd simulate --campaign configs/campaigns/paper_per_run.yaml --out $(GEN)/per_run/raw
	$(BIN)/fdd train --data $(GEN)/per_run/raw --artifacts artifacts --protocol grouped --models xgboost --exp paper-perrun-grouped $(PURE) $(FIVE)
	$(BIN)/fdd simulate --campaign configs/campaigns/magnitudes.yaml --out $(GEN)/magnitudes-train/raw
	$(BIN)/fdd train --data $(GEN)/magnitudes-train/raw --artifacts artifacts --protocol grouped --models xgboost --exp magnitudes-grouped $(PURE) $(FIVE)
	$(BIN)/fdd simulate --campaign configs/campaigns/paper_stretch.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd features --data $(STRETCH_DATA) --out $(STRETCH_FEATURES) $(PURE)
	test -f artifacts/stretch-paper-grouped/metrics.json || $(TRAIN_STRETCH) --campaign configs/campaigns/paper_stretch.yaml --exp stretch-paper-grouped
	for p in ideal stretch; do for s in $(SHIFTS); do set -- $$(echo $$s | tr : ' '); \
	  $(BIN)/fdd simulate --campaign configs/campaigns/$$2.yaml --profile $$p --out $(GEN)/$$p/$$1/raw || exit 1; done; done
	for s in $(SHIFTS); do set -- $$(echo $$s | tr : ' '); \
	  for e in paper-grouped paper-perrun-grouped magnitudes-grouped; do \
	    $(BIN)/fdd evaluate --exp $$e --data $(GEN)/ideal/$$1/raw --policy $$3 --name $$1 || exit 1; done; \
	  $(BIN)/fdd evaluate --exp stretch-paper-grouped --data $(GEN)/stretch/$$1/raw --policy $$3 --name $$1 || exit 1; done
	for e in paper-grouped paper-perrun-grouped magnitudes-grouped stretch-paper-grouped; do $(BIN)/fdd report --exp $$e || exit 1; done
	$(BIN)/python scripts/generalisation.py --out reports/generalisation.md

# Alarms a robot can live with (docs/protocol.md, README): the diagnoser for a robot, grouped
# XGBoost on the stretch paper campaign under the default window policy (fault_active), on
# windows every second (ROBOT_STRIDE samples: the layer decides as often), its decision
# layer fitted on its training runs, its alarm thresholds on four hours of Normal
# driving from a seed of their own (ALARM_DATA), scored unchanged on stretch sets it never
# saw: fresh seeds, mid-run onsets and four other hours of Normal driving; the table goes
# into reports/generalisation.md with the other diagnosers.
ROBOT := stretch-robot-grouped
ROBOT_STRIDE := 10
ALARM_DATA := $(GEN)/stretch/calibration/raw
ALARM_SETS := fresh:paper_fresh onsets:mid_run_onsets long:long_normal
alarms: install
	$(BIN)/fdd simulate --campaign configs/campaigns/paper_stretch.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd simulate --campaign configs/campaigns/normal_calibration.yaml --profile stretch --out $(ALARM_DATA)
	$(BIN)/fdd train --data $(STRETCH_DATA) --campaign configs/campaigns/paper_stretch.yaml --artifacts artifacts --protocol grouped --models xgboost --exp $(ROBOT) --alarm-data $(ALARM_DATA) --stride $(ROBOT_STRIDE) $(FIVE)
	for s in $(ALARM_SETS); do set -- $$(echo $$s | tr : ' '); \
	  $(BIN)/fdd simulate --campaign configs/campaigns/$$2.yaml --profile stretch --out $(GEN)/stretch/$$1/raw || exit 1; \
	  $(BIN)/fdd evaluate --exp $(ROBOT) --data $(GEN)/stretch/$$1/raw --name $$1 || exit 1; done
	$(BIN)/fdd report --exp $(ROBOT)
	$(BIN)/python scripts/generalisation.py --out reports/generalisation.md

# Unknown faults, leave one fault out (docs/protocol.md): for each of the extended stretch
# campaign's nine fault classes, a grouped XGBoost trained without its runs; the share of its
# episodes raised as a fault and as Unknown, and false alarms on four unseen hours of Normal.
LOFO_TRIALS ?= 3  # nine trainings on the 108 runs: about 45 minutes on 2 cores
unknown-faults: install
	$(BIN)/fdd simulate --campaign configs/campaigns/extended_stretch.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd simulate --campaign configs/campaigns/long_normal.yaml --profile stretch --out $(GEN)/stretch/long/raw
	$(BIN)/fdd simulate --campaign configs/campaigns/normal_calibration.yaml --profile stretch --out $(ALARM_DATA)
	$(BIN)/python scripts/leave_one_fault_out.py --data $(STRETCH_DATA) --campaign configs/campaigns/extended_stretch.yaml \
	  --normal $(GEN)/stretch/long/raw --alarm-data $(ALARM_DATA) --trials $(LOFO_TRIALS) --out reports/unknown_faults.md

# Detectability of the physical faults (README "Faults found by cross-checking the sensors"): the
# physical campaign (gyro and accelerometer bias in the IMU's readings, one wheel's encoder
# scale, at 1x, 3x and 10x the sensors' specifications with mid-run onsets, at 3x and 10x from
# the start), grouped XGBoost with and without the redundancy family, each also scoring the
# 1x biases from the start (inside the units' spread); and the paper's faults at sizes drawn per
# run (magnitudes.yaml under stretch); F1 against size from every run's held-out predictions,
# with run-bootstrap intervals (scripts/detectability.py).
PHYS_DATA := data/physical/raw
PHYS_FEATURES := data/physical/features/windows.parquet
INSIDE_DATA := data/physical/inside/raw
INSIDE_FEATURES := data/physical/inside/features/windows.parquet
DETECT_TRIALS ?= 10
MAG_STRETCH := $(GEN)/stretch/magnitudes-train/raw
TRAIN_PHYS := $(BIN)/fdd train --data $(PHYS_DATA) --features $(PHYS_FEATURES) --artifacts artifacts --protocol grouped --models xgboost --trials $(DETECT_TRIALS)
detectability: install
	$(BIN)/fdd simulate --campaign configs/campaigns/physical.yaml --out $(PHYS_DATA)
	$(BIN)/fdd simulate --campaign configs/campaigns/physical_inside_spread.yaml --out $(INSIDE_DATA)
	$(BIN)/fdd features --data $(PHYS_DATA) --out $(PHYS_FEATURES)
	$(BIN)/fdd features --data $(INSIDE_DATA) --out $(INSIDE_FEATURES)
	mkdir -p reports
	$(TRAIN_PHYS) --campaign configs/campaigns/physical.yaml --exp physical-grouped
	$(TRAIN_PHYS) --campaign configs/campaigns/physical.yaml --exp physical-five-grouped $(FIVE)
	for e in physical-grouped physical-five-grouped; do \
	  $(BIN)/fdd evaluate --exp $$e --data $(INSIDE_DATA) --features $(INSIDE_FEATURES) --name inside || exit 1; \
	  $(BIN)/python scripts/detectability.py artifacts/$$e --evaluation inside \
	    --figure docs/figures/detectability-$$e.png --table reports/detectability-$$e.md || exit 1; done
	$(BIN)/fdd simulate --campaign configs/campaigns/magnitudes.yaml --profile stretch --out $(MAG_STRETCH)
	$(BIN)/fdd train --data $(MAG_STRETCH) --artifacts artifacts --protocol grouped --models xgboost --trials $(DETECT_TRIALS) --exp stretch-magnitudes-grouped
	$(BIN)/python scripts/detectability.py artifacts/stretch-magnitudes-grouped \
	  --figure docs/figures/detectability-stretch-magnitudes-grouped.png --table reports/detectability-stretch-magnitudes-grouped.md

# The extended stretch campaign (issue 27: the physical faults at 3x and 10x their sensors'
# specifications, with mid-run onsets and from the start; every window, the default policy),
# grouped XGBoost with every feature family and without the redundancy family: per class F1
# with run-bootstrap intervals from every run's held-out predictions, by size
# (scripts/detectability.py), and SHAP per class in each report.
EXT_FEATURES := data/stretch/features/windows.parquet
EXT_TRIALS ?= 10
TRAIN_EXT := $(BIN)/fdd train --data $(STRETCH_DATA) --features $(EXT_FEATURES) --campaign configs/campaigns/extended_stretch.yaml --artifacts artifacts --protocol grouped --models xgboost --trials $(EXT_TRIALS)
extended: install
	$(BIN)/fdd simulate --campaign configs/campaigns/extended_stretch.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd features --data $(STRETCH_DATA) --out $(EXT_FEATURES)
	$(TRAIN_EXT) --exp extended-grouped
	$(TRAIN_EXT) --exp extended-five-grouped $(FIVE)
	mkdir -p reports
	for e in extended-grouped extended-five-grouped; do \
	  $(BIN)/python scripts/detectability.py artifacts/$$e --table reports/extended-$$e.md || exit 1; \
	  $(BIN)/fdd report --exp $$e || exit 1; done

# How much of ACC_Fault is the paper's tell (README): the extended stretch campaign with the IMU
# biases fused into the pose (extended_stretch_fused.yaml; every window, the default policy),
# grouped XGBoost with every feature and without those of the published pose's own speed and
# acceleration, which only Eq. 7-8's sideways swing makes exceed what the wheels can do; per
# class F1 from every run's held-out predictions.
TELL := tf_speed_*,tf_accel_*,tf_amcl_speed_diff_*,tf_cmd_speed_*,cmd_speed_tf_speed_corr,tf_ax_cmd_accel_corr,sensor_delta_mean,speed_odom_lidar_*,accel_imu_odom_*
TRAIN_FUSED := $(BIN)/fdd train --data $(STRETCH_DATA) --features $(EXT_FEATURES) --campaign configs/campaigns/extended_stretch_fused.yaml --artifacts artifacts --protocol grouped --models xgboost --trials $(DETECT_TRIALS)
tell: install
	$(BIN)/fdd simulate --campaign configs/campaigns/extended_stretch_fused.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd features --data $(STRETCH_DATA) --out $(EXT_FEATURES)
	$(TRAIN_FUSED) --exp fused-grouped
	$(TRAIN_FUSED) --exp fused-notell-grouped --exclude '$(TELL)'
	mkdir -p reports
	for e in fused-grouped fused-notell-grouped; do $(BIN)/python scripts/detectability.py artifacts/$$e --table reports/tell-$$e.md || exit 1; done

# The diagnoser for a robot whose world is uncertain (issue 29, docs/realism.md "The randomised
# profile"): grouped XGBoost on the randomised campaign (every run its own draw of LiDAR,
# materials, odometry, IMU, AMCL and navigation parameters, a drawn room, drawn fault sizes),
# its alarm thresholds on four hours of randomised Normal driving, scored unchanged on fresh
# randomised worlds, four hours of randomised Normal driving from another seed, and the
# extended stretch campaign (the one guess at a Stretch).
# RAND_CAMPAIGN=randomised_4x RAND=randomised4x-grouped: the same on four times the runs.
RAND_CAMPAIGN ?= randomised
RAND ?= randomised-grouped
RAND_DATA := data/$(RAND_CAMPAIGN)/raw
randomised: install
	$(BIN)/fdd simulate --campaign configs/campaigns/$(RAND_CAMPAIGN).yaml --out $(RAND_DATA)
	$(BIN)/fdd simulate --campaign configs/campaigns/normal_calibration.yaml --profile randomised --out $(GEN)/randomised/calibration/raw
	$(BIN)/fdd train --data $(RAND_DATA) --campaign configs/campaigns/$(RAND_CAMPAIGN).yaml --artifacts artifacts --protocol grouped --models xgboost --trials $(EXT_TRIALS) --exp $(RAND) --alarm-data $(GEN)/randomised/calibration/raw
	$(BIN)/fdd simulate --campaign configs/campaigns/randomised_fresh.yaml --out data/worlds/randomised/test/raw
	$(BIN)/fdd evaluate --exp $(RAND) --data data/worlds/randomised/test/raw --name world-randomised
	$(BIN)/fdd simulate --campaign configs/campaigns/long_normal.yaml --profile randomised --out $(GEN)/randomised/long/raw
	$(BIN)/fdd evaluate --exp $(RAND) --data $(GEN)/randomised/long/raw --name randomised-long
	$(BIN)/fdd simulate --campaign configs/campaigns/extended_stretch.yaml --out $(STRETCH_DATA)
	$(BIN)/fdd evaluate --exp $(RAND) --data $(STRETCH_DATA) --campaign configs/campaigns/extended_stretch.yaml --name stretch-extended
	$(BIN)/fdd report --exp $(RAND)

# The transfer matrix (issue 29, README "One diagnoser for many worlds"): the randomised
# campaign's scenarios and seeds simulated under ideal and stretch too, a grouped XGBoost
# trained in each world (alarm thresholds on four hours of Normal in that world), and every
# diagnoser scored unchanged on randomised_fresh.yaml's test runs simulated in every world:
# ideal, stretch, fresh randomised draws, and the two worlds no diagnoser trains on
# (unseen_lidar: a Hokuyo UST-10LX; unseen_base: a loaded base). The randomised-plus-ideal
# diagnoser trains on one folder holding the randomised campaign's runs and its scenarios under
# ideal from another campaign seed (12000: no ideal run is the twin of a randomised one, with
# its room, goals and fault schedule), the ideal runs' ids prefixed; its alarm thresholds on
# Normal driving in both worlds. The table goes into reports/generalisation.md.
WORLDS := ideal stretch randomised unseen_lidar unseen_base
MIXED := data/worlds/mixed
transfer: randomised
	for p in ideal stretch; do \
	  $(BIN)/fdd simulate --campaign configs/campaigns/randomised.yaml --profile $$p --out data/worlds/$$p/train/raw || exit 1; \
	  $(BIN)/fdd simulate --campaign configs/campaigns/normal_calibration.yaml --profile $$p --out data/worlds/$$p/calibration/raw || exit 1; \
	  $(BIN)/fdd train --data data/worlds/$$p/train/raw --artifacts artifacts --protocol grouped --models xgboost --trials $(EXT_TRIALS) --exp $$p-worlds-grouped --alarm-data data/worlds/$$p/calibration/raw || exit 1; done
	$(BIN)/fdd simulate --campaign configs/campaigns/$(RAND_CAMPAIGN).yaml --out $(MIXED)/train/raw
	$(BIN)/fdd simulate --campaign configs/campaigns/$(RAND_CAMPAIGN).yaml --profile ideal --seed 12000 --id-prefix ideal- --out $(MIXED)/train/raw
	$(BIN)/fdd simulate --campaign configs/campaigns/normal_calibration.yaml --profile randomised --out $(MIXED)/calibration/raw
	$(BIN)/fdd simulate --campaign configs/campaigns/normal_calibration.yaml --profile ideal --id-prefix ideal- --out $(MIXED)/calibration/raw
	$(BIN)/fdd train --data $(MIXED)/train/raw --artifacts artifacts --protocol grouped --models xgboost --trials $(EXT_TRIALS) --exp mixed-worlds-grouped --alarm-data $(MIXED)/calibration/raw
	for p in $(WORLDS); do \
	  $(BIN)/fdd simulate --campaign configs/campaigns/randomised_fresh.yaml --profile $$p --out data/worlds/$$p/test/raw || exit 1; \
	  for e in ideal-worlds-grouped stretch-worlds-grouped $(RAND) mixed-worlds-grouped; do \
	    $(BIN)/fdd evaluate --exp $$e --data data/worlds/$$p/test/raw --name world-$$p || exit 1; done; done
	$(BIN)/python scripts/generalisation.py --out reports/generalisation.md

# Look at a report as a browser shows it: headless Chromium to a full-page PNG.
REPORT ?= demo/report/index.html
report-png: install
	$(BIN)/python scripts/render_report.py $(REPORT) $(dir $(REPORT))page.png

fault-figures: install
	$(BIN)/python scripts/fault_figures.py docs/figures

realism-figures: install
	$(BIN)/python scripts/realism_figures.py docs/figures

clean:
	rm -rf demo data artifacts reports .pytest_cache .ruff_cache
