"""The simulator layer: highway-env scenarios whose connected vehicles perceive, describe their
view in structured English, share facts through a roadside unit and drive by the duties they hold.

The only package of golsc_rules that imports highway_env and gymnasium (docs/replay.md).
"""
