"""Goal-oriented communication: rounds of uplink, fusion, closure and downlink.

`STRATEGIES` lives here, free of the numeric imports, so that the command line can check a
strategy name without loading the encoder."""

STRATEGIES = ("semantic", "uniform", "premise", "full", "none")
