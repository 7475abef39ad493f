# The synthetic circuit of `nwn bench` (nwn/bench/engine.py): the instances and relations it is
# built on. The benchmark adds a random module of the requested size (SyntheticShape) and
# couplings over these relations, both directions, alternating between the relations in the
# order given here. The shape follows a hexapod controller: six instances joined by
# ipsilateral and contralateral neighbour relations.
nwn_bench_circuit: 1
instances: [L1, R1, L2, R2, L3, R3]
relations:
  ipsi: {roles: [front, back], pairs: [[L1, L2], [L2, L3], [R1, R2], [R2, R3]]}
  contra: {roles: [left, right], pairs: [[L1, R1], [L2, R2], [L3, R3]]}
