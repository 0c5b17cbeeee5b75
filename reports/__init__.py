"""The safety case: GSN argument and report renderers built from the evidence."""
