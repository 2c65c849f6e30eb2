"""Designing a leaf for an object (docs/model.md §11): from the object's mass and size, a drop
height and a laser bed to the designs that cut on the bed, capture the object at that height and
hold it with the largest margin, evaluated through the sweep engine (:mod:`leaffab.sweep`)."""
