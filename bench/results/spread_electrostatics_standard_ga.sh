#!/usr/bin/env bash
# GA's electrostatics off against on at the standard scale: the study of
# spread_electrostatics_standard.sh for GA (its clumps; about 35 min off and longer on per run,
# one core), with the same record of finished runs.
PRESETS=${PRESETS:-ga} ES_STD_TITLE="GA's electrostatics off against on at the standard scale" \
  exec bash "$(dirname "$0")/spread_electrostatics_standard.sh"
