# SPDX-License-Identifier: MIT
# The checks of the multi-host tests (multihost_lcm.sh, multihost_dds.sh), sourced after
# they define run_spread (start the named nodes across the namespaces and wait) and set
# $bin (the skyobs command) and $work: planets and two generated topologies across three
# hosts must give the in-process states and digests, paced too (the processes of three
# hosts agree on one epoch; their start skew is printed). Sets $fail.
fail=0
# Planets, one body per process, over three hosts.
run_spread "planets --stop 4000" red green blue yellow
have=$(cat "$work"/{red,green,blue,yellow}.out | grep '^planet_state')
want=$("$bin" dsaam planets --stop 4000 --executor single --state | grep '^planet_state')
if [ "$want" != "$have" ]; then
  echo "FAIL planets:"; echo "in process:"; echo "$want"; echo "across hosts:"; echo "$have"; fail=1
else
  echo "planets: 4 bodies on 3 hosts, exact states equal"
fi

# Planets paced across the hosts (4000 ticks at 0.01: 0.4 s): the same states, and the
# spread of the processes' first-event lateness (the start skew) for the record.
run_spread "planets --stop 4000 --realtime 0.01" red green blue yellow
have=$(cat "$work"/{red,green,blue,yellow}.out | grep '^planet_state')
if [ "$want" != "$have" ]; then
  echo "FAIL paced planets:"; echo "in process:"; echo "$want"; echo "across hosts:"; echo "$have"; fail=1
else
  skew=$(cat "$work"/{red,green,blue,yellow}.out | awk '/^timing_node/ {
    if (n == 0 || $5 < lo) lo = $5; if (n == 0 || $5 > hi) hi = $5; n++ }
    END { printf "%.1f", (hi - lo) / 1000 }')
  echo "paced planets: 4 bodies on 3 hosts, exact states equal, start skew $skew us"
fi

# Generated topologies.
for seed in 5 23; do
  "$bin" dsaam generate --seed $seed --stop 150 >"$work/topo$seed.yaml"
  nodes=$(grep -E '^  - name: n[0-9]+$' "$work/topo$seed.yaml" | awk '{print $3}')
  run_spread "$work/topo$seed.yaml" $nodes
  want=$("$bin" dsaam run "$work/topo$seed.yaml" --executor single | grep '^node ')
  have=$(for n in $nodes; do grep '^node ' "$work/$n.out"; done)
  if [ "$want" != "$have" ]; then
    echo "FAIL topology $seed:"; echo "in process:"; echo "$want"; echo "across hosts:"; echo "$have"; fail=1
  else
    echo "topology $seed: $(echo "$have" | wc -l) nodes on 3 hosts, digests equal"
  fi
done
