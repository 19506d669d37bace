"""Generated Python of the robot's LCM types (`python3 -m bus_schemas.lcm_generate` rewrites sk8o_lcm/)."""
