"""Global planning: the improved A* of MAAPF and its traditional / ablated variants."""
