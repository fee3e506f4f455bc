"""Drake LeafSystems (and small Diagrams) of the controller and its environment."""
