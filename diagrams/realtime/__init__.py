"""Real time: the controller paced by the wall clock against a device over the link, and a device emulator."""
