"""Device interfaces (arm driver, pose source), each with a simulated and a real implementation."""
