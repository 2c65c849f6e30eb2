"""Drop dynamics and the capture window (DESIGN-NOTES section 9; README "The drop model")."""
