"""Crease springs, the PET perforation rule and the energy landscape (DESIGN-NOTES sections 5, 6)."""
