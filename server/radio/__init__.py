"""Radio: frame v1 codec (pure) and the serial link adapter that sends the newest plan."""
