"""The ``osmag-tool`` command line: one module per command, all thin adapters."""
