"""Drake LeafSystems and Diagram builders, one subpackage per capability (`pulling`,
`rearrangement`, `contact_modes`, `primitives`) that imports no other. At the top, what every
capability shares: scenario files (`scenario_files`, `yaml_schema`), the run folder and its
simulate-and-record loop (`run_folder`, `interruption`), the stations' shared observers
(`world`), model paths (`models`, `paths`), errors, and the `primitives` command (`cli`)."""
