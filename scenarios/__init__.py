"""Test scenarios as a product: scenario files (a mission, a world, expectations, events, variations),
expanded into runs, run in lockstep simulation (here, in parallel processes, or on a Dask cluster),
judged against their expectations and reported (a live table, JUnit XML, an HTML page).

`sk8o test PATH...` is the command; `tests/scenarios/` runs the project's own scenarios through it.
"""
