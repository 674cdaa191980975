"""MAARCO tracking controller: the control law as a numpy library, and the controller node."""
