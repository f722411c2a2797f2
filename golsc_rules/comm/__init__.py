"""Goal-oriented communication: rounds of uplink, fusion, closure and downlink."""
