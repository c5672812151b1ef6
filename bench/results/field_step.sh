#!/usr/bin/env bash
# Wall-clock cost of the charge and field stages, the conductor model among them, relative to
# the contact-only step (peer bed, one thread, 300 steps, best of 2; bench/dem_field.sh in its
# default mode), and the error of holding the field's slow parts (bench/dem_conductor_hold.sh;
# about 8 minutes in all).
source "$(dirname "$0")/_lib.bash"
echo "## Step cost with the conductor model"
echo
echo "\`STEPS=300 REPEAT=2 BIN=target/release/tribospread bash bench/dem_field.sh\` (the case"
echo "\`conductor_field\`: \`[charge] model = \"conductor\"\` with GA's film and \`[field.conductors]\`;"
echo "cost_x is the step's wall-clock cost over contact_only's, best of the repeats;"
echo "\`conductor_field_lean\` is the same physics with the network solve at \`[charge] tolerance ="
echo "1e-4\` and the induced dipoles within one largest diameter, \`[field.conductors]"
echo "dipole_range_diameters = 1\`; their errors in the tables below):"
echo
echo '```'
STEPS=300 REPEAT=2 bash "$ROOT/bench/dem_field.sh"
echo '```'
echo
echo "Holding the slow parts of the field stage against recomputing them every step:"
echo "\`BIN=target/release/tribospread bash bench/dem_conductor_hold.sh\` (the case"
echo "\`conductor_field\` at 290 steps, 40 steps after its last field evaluation; charges and forces"
echo "against the run with \`update_every = 1\`; \`dipole_every\` = m recomputes the induced dipoles"
echo "at every m-th field evaluation only, default 1; the lean set of the cost table, each of its"
echo "two changes alone, and a dipole range 5 % shorter than the default, beside them)."
echo "The second table is the truncation of the induced-dipole sum at its range, from the forces of"
echo "the first step (one configuration for every case, so that the differences are the truncation"
echo "alone), against the range of the field's own cutoff, 5 D_max:"
echo
bash "$ROOT/bench/dem_conductor_hold.sh"
