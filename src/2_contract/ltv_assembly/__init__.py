"""Contract-level assembly: the scenario schema and validation, and the blocks built from a scenario."""
