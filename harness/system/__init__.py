"""What is simulated: scenarios, loading them, SSP reading, the assembled System, roles, results."""
