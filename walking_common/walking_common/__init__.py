"""Node plumbing shared by the walking packages (``node_util.run_node`` and
``node_util.ParameterGroups``, ``parameters``: parameters from dataclasses, ``config_files``,
``messages``: stamp and orientation conversions)."""
