"""The devices: one package each (five_link, delta) and the registry that names them."""
