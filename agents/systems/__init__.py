"""System assemblies: what ``hearth demo``, ``home`` and ``coach`` wire together, the agent registry and
the launch of agents in a process."""
