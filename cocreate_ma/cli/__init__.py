"""The ``cocreate`` command: one module per group of subcommands.

Parsing and printing only (:mod:`.main` is the entry point); the work is
done by the stages below, which it may all import.
"""
