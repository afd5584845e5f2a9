"""quatspec's generator: reads spec/, writes generated/ through one folder per target."""
