"""One module per ``maapf`` sub-command; see :mod:`maapf_mj.cli`."""
