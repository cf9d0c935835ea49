"""The built-in simulator: physics, the robots' firmware, referee, opposition and metrics."""
