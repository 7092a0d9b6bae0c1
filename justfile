# Recipes for the airgun workspace (https://github.com/casey/just).

# Fire the benchmark shot.
shot *ARGS:
    cargo run --release -p airgun-cli -- shot {{ARGS}}

# The test command of the README (what CI runs).
test:
    cargo test --workspace

# Everything CI checks.
ci:
    bash .ci/run
