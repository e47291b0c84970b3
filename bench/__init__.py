"""The world around plant and controller: DBC codec, nodes on a python-can bus, clocks, MCAP, scenarios, CLI."""
