"""Z3 proofs of arbitration-graph properties, with replayed counterexamples."""
