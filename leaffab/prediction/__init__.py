"""Drop-threshold prediction, the E_Gap map and PET gap tuning (DESIGN-NOTES section 6)."""
