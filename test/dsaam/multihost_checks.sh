# SPDX-License-Identifier: MIT
# The checks of the multi-host tests (multihost_lcm.sh, multihost_dds.sh), sourced after
# they define run_spread (start the named nodes across the namespaces and wait) and set
# $bin (the skyobs command) and $work: planets and two generated topologies across three
# hosts must give the in-process states and digests. Sets $fail.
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
