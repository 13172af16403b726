"""Deploying Hearth across processes and machines: layouts, the `hearth up` supervisor, bus security."""
