#!/usr/bin/env bash
# Two tables of the charge and field stages (dem/examples/charge_tables.rs): the error of holding
# the field k − 1 steps (`hold`: a charged cloud falling onto a grounded plate) and the
# backward-Euler relaxation window and solver tolerance on the 10,000-sphere peer bed (`window`).
#
# usage: bench/dem_charge_tables.sh [hold|window|all]     (default all)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p dem --example charge_tables >&2
exec target/release/examples/charge_tables "${1:-all}"
