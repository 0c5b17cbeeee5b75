"""The paper's driving behaviors and arbitration graphs (section III-C/D)."""
