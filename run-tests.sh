#!/usr/bin/env bash
# Every test. Installs what is missing (system packages, clippy, Python venv with FMPy),
# idempotently, lints the workspace (clippy, warnings are errors), packages the FMUs, runs the
# whole workspace's tests, then the Dask cluster test (as root: it makes network namespaces),
# then verifies the packaged FMUs against the benchmark
# trajectories (tests/benchmarks) with JUnit output in target/verify-junit.xml.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
[ -x "$HOME/.cargo/bin/cargo" ] && export PATH="$HOME/.cargo/bin:$PATH"
./scripts/setup.sh --python
export AEM_PYTHON="$PWD/.venv/bin/python"
export AEM_REQUIRE_FMPY=1
if cargo clippy --version >/dev/null 2>&1; then
  echo "run-tests.sh: cargo clippy --workspace --all-targets -- -D warnings"
  cargo clippy --workspace --all-targets -- -D warnings
else
  echo "run-tests.sh: cargo clippy is not installed (see scripts/setup.sh): lint step SKIPPED" >&2
fi
cargo xtask fmu
cargo test --release --workspace
target="${CARGO_TARGET_DIR:-$PWD/target}"
# Left out of the workspace run (#[ignore]): it needs root for its network namespaces, and
# here it must run, and pass, as exactly one test.
cluster=dask_swarm_on_a_cluster_of_network_hosts
echo "run-tests.sh: $cluster (tests/python_examples.rs; root, network namespaces)"
cargo test --release --test python_examples -- --ignored --exact "$cluster" 2>&1 |
  tee "$target/$cluster.log"
grep -q "test result: ok. 1 passed" "$target/$cluster.log" || {
  echo "run-tests.sh: $cluster did not run as one passing test" >&2
  exit 1
}
cargo run --release --quiet -- verify "$target/fmu" --junit "$target/verify-junit.xml"
