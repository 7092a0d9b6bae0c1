# Recipes for the airgun workspace (https://github.com/casey/just).

# Fire the benchmark shot (extra arguments go to `airgun shot`).
shot *ARGS:
    cargo run --release -p airgun-cli -- shot {{ARGS}}

# The test command of the README (what CI runs).
test:
    cargo test --workspace

# The Python package's test command of the README (what CI runs after `test`): build
# the CLI it is compared with, install the package as a user would, run pytest.
test-python:
    cargo build --release -p airgun-cli
    python3 -m pip install ./crates/airgun-py
    python3 -m pytest -q crates/airgun-py/tests

# Regenerate validation/python/SCALING.md: Python overhead per shot and the Dask sweep
# (LocalCluster of 1 and 2 workers) against airgun sweep on about SHOTS benchmark-like
# shots (about 6 minutes at 10^5 on 2 cores; needs pip install ./crates/airgun-py and
# dask[distributed]).
python-scaling SHOTS="100000":
    cargo build --release -p airgun-cli
    python3 -m pip install ./crates/airgun-py
    python3 crates/airgun-py/bench/scaling.py --shots {{SHOTS}} --out validation/python/SCALING.md

# Regenerate validation/REPORT.md and validation/figures/ from the data and the model
# (the paper's protocol, the joint fit with cross-validation, the reconciliation; about 40 s).
validate:
    cargo run --release -p airgun-cli -- validate --out validation

# Regenerate paper/REPRODUCTION.md and paper/figures/ (firing cycle, parametric studies).
paper:
    cargo run --release -p airgun-cli -- paper --out paper

# Fit Table 2 from the command line: per-pellet skirt friction and one breaking force,
# with leave-one-out cross-validation and a plot (extra arguments go to `airgun fit`).
fit-table2 *ARGS:
    cargo run --release -p airgun-cli -- fit --data validation/data/table2.csv --free-by pellet:pellet.skirt_friction --free pellet.breaking_force_kgf=0:20 {{ARGS}}

# Criterion benchmarks of the integrators (CVODE among them), the stiff test set, the
# validation and the fits.
bench:
    cargo bench -p airgun-benches --features cvode

# Everything CI checks.
ci:
    bash .ci/run

# Regenerate paper/NUMERICS.md, paper/data/ and paper/figures/numerics-* (the
# full integrator study with SUNDIALS CVODE beside the workspace's methods, about
# 15 minutes in release mode on 2 cores; the cvode feature builds SUNDIALS, which
# needs cmake and libclang-dev).
study:
    cargo run --release -p airgun-cli --features cvode -- study --out paper --preset full

# Regenerate paper/TESTSET.md: the stiff test set (ROBER, HIRES, OREGO, VDPOL, POLLU,
# BEAM) with every implicit integrator, CVODE included, at rtol 1e-4 to 1e-10 (about
# 3 minutes, BEAM's undamped modes most of it).
testset:
    cargo run --release -p airgun-cli --features cvode -- testset --out paper

# The reduced study (about 30 seconds), written to target/study-quick.
study-quick:
    cargo run --release -p airgun-cli -- study --out target/study-quick --preset quick

# Regenerate validation/CAMPAIGN.md: random valid guns, every integrator, rtol = atol
# in {1e-2, 1e-3, 1e-5, 1e-7, 1e-9}, 40 and 400 elements (issue 15): GUNS guns at 40
# elements for the native NDF/BDF and diffsol's BDF, a tenth at 400 elements; a tenth
# and a hundredth for the slower methods (509 s at 300 guns on 2 cores in the last run, beside another campaign).
campaign GUNS="300":
    cargo run --release -p airgun-cli -- campaign --guns {{GUNS}} --out validation

# The campaign of the fast implicit integrators (the default native NDF, the native BDF
# and diffsol's BDF) at GUNS guns at 40 elements and a tenth at 400, written to
# validation/campaign-fast/CAMPAIGN.md (about half an hour at 10^4 guns on 2 cores;
# ONLY=ndf for the default alone, about 9 minutes).
campaign-fast GUNS="10000" ONLY="ndf,native-bdf,bdf":
    cargo run --release -p airgun-cli -- campaign --guns {{GUNS}} --only {{ONLY}} --out validation/campaign-fast

# The campaign of the slow methods at GUNS guns at 40 elements: the partitioned and modal
# schemes and ESDIRK34 (ONLY), written to validation/campaign-slow/CAMPAIGN.md (18 minutes
# at 10^3 guns on 2 cores).
campaign-slow GUNS="1000" ONLY="partitioned,modal,esdirk34":
    cargo run --release -p airgun-cli -- campaign --slow --guns {{GUNS}} --only {{ONLY}} --out validation/campaign-slow

# The slow campaign's two costliest methods, TR-BDF2 (its tightened tolerance at 1e-9) and
# Tsit45 (explicit: its stiff guns run to the 10^6-step limit, then the NDF), written to
# validation/campaign-slowest/CAMPAIGN.md (58 minutes at 10^3 guns on 2 cores).
campaign-slowest GUNS="1000" ONLY="trbdf2,tsit45":
    cargo run --release -p airgun-cli -- campaign --slow --guns {{GUNS}} --only {{ONLY}} --out validation/campaign-slowest

# The shots the campaigns' 10^6-step limit stops (TR-BDF2 and the partitioned scheme at
# 1e-9), with the methods' own limit of 10^7: both at 1e-9 at GUNS guns at 40 elements,
# written to validation/campaign-budget/CAMPAIGN.md.
campaign-budget GUNS="1000":
    cargo run --release -p airgun-cli -- campaign --slow --guns {{GUNS}} --only trbdf2,partitioned --tolerances 1e-9 --step-limit 10000000 --out validation/campaign-budget

# Tsit45 switching to the native NDF where its step is held by stability (tsit45-ndf)
# at GUNS/10 guns at 40 elements and GUNS/100 at 400 (Plan::full's share of a slow
# method), written to validation/campaign-switching/CAMPAIGN.md (64 s at 10^4 on 2 cores in the last run, beside another campaign).
campaign-switching GUNS="10000":
    cargo run --release -p airgun-cli -- campaign --guns {{GUNS}} --only tsit45-ndf --out validation/campaign-switching

# The NDF / modal composite (ndf-modal) at GUNS guns at 40 elements and a tenth at 400,
# written to validation/campaign-ndf-modal/CAMPAIGN.md.
campaign-ndf-modal GUNS="10000":
    cargo run --release -p airgun-cli -- campaign --guns {{GUNS}} --only ndf-modal --out validation/campaign-ndf-modal

# The native NDF's variants the campaign does not fire by default, with stability-limit
# detection (ndf-stald) and with tolerance proportionality (ndf-prop), at GUNS guns at 40
# elements and a tenth at 400, written to validation/campaign-native/CAMPAIGN.md (809 s at
# 10^4 guns on 2 cores).
campaign-native GUNS="10000":
    cargo run --release -p airgun-cli -- campaign --guns {{GUNS}} --only ndf-stald,ndf-prop --out validation/campaign-native

# SUNDIALS CVODE (cargo feature cvode) at GUNS guns at 40 elements and a tenth at 400,
# with the methods' own step limit of 10^7, written to validation/campaign-cvode/CAMPAIGN.md
# (314 s at 10^3 guns; at the usual 10^6 steps, 439 s beside CI and 2 shots at the limit).
campaign-cvode GUNS="1000":
    cargo run --release -p airgun-cli --features cvode -- campaign --guns {{GUNS}} --only cvode --step-limit 10000000 --out validation/campaign-cvode

# The paper's explicit Euler at its default step, 2e-8 s (the campaign's tolerance is
# Euler's step) with the methods' own step limit of 10^7 (a shot to 50 ms takes 2.5 million), at
# GUNS guns at 40 elements, written to validation/campaign-euler/CAMPAIGN.md (197 s). A shot
# whose step leaves the domain is fired again at the step its failure names.
campaign-euler GUNS="1000":
    cargo run --release -p airgun-cli -- campaign --slow --guns {{GUNS}} --only euler --tolerances 2e-8 --step-limit 10000000 --out validation/campaign-euler

# The small campaign (a few seconds), written to target/campaign-small.
campaign-small:
    cargo run --release -p airgun-cli -- campaign --small --out target/campaign-small
