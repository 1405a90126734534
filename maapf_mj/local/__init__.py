"""Local planning: potential fields, the local map and goal, and the MAAPF fusion logic."""
