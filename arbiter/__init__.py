"""The thin command line: ``arbiter verify | simulate | fuzz | report | safety-case``."""
