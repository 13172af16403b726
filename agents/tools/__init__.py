"""Tools around the agents: operator console, recording, benchmarks and deployment."""
