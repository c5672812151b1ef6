#!/usr/bin/env bash
# What the clump members' contact mass does to spreading: GA and P-shape at the quick scale,
# seeds 1-2, with the exact effective mass (the default) and with the clump's mass
# (`[powder] clump_mass = "body"`, LIGGGHTS' convention); about 25 minutes.
source "$(dirname "$0")/_lib.bash"
echo "## Clump contact mass in spreading: exact against body mass"
echo
echo "\`tribospread spread --scenario S.toml --seed N --json\` with S.toml = \`preset = \"P\"\`,"
echo "\`scale = \"quick\"\` and \`[powder] clump_mass = \"exact\"\` or \`\"body\"\`:"
echo
echo "| preset | clump_mass | seed | packing (%) | Sa (µm) | mass flow (µg per bin) | avalanche (°) |"
echo "|---|---|---|---|---|---|---|"
for p in ga p-shape; do
  for m in exact body; do
    printf 'preset = "%s"\nscale = "quick"\n[powder]\nclump_mass = "%s"\n' "$p" "$m" >"$WORK/$p-$m.toml"
    for s in 1 2; do
      "$BIN" spread --scenario "$WORK/$p-$m.toml" --seed "$s" --json >"$WORK/$p-$m-$s.json"
      jq -r --arg p "$p" --arg m "$m" --arg s "$s" '
        def f(d): if . == null then "–" else (. * pow(10; d) | round / pow(10; d) | tostring) end;
        "| \($p) | \($m) | \($s) | \(.packing_density_pct | f(1)) | \(.sa_um | f(1)) | \(.mass_flow_mean_ug | f(2)) | \(.avalanche_angle_deg | f(1)) |"' \
        "$WORK/$p-$m-$s.json"
    done
  done
done
