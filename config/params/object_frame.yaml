# The carried object: an open aluminium frame (1.2 x 1.2 x 0.3 m) with flotation, grasped at its
# corners. Dynamic parameters are estimates (an open frame has far less added mass than a solid
# box of the same envelope); the controllers know the geometry but not these numbers.
object:
  size_m: [1.2, 1.2, 0.3]
  mass_kg: 20.0
  volume_m3: 0.0190                 # rho V = 19.5 kg: 0.5 kg (4.9 N) negatively buoyant
  added_mass: [10.0, 10.0, 20.0, 2.0, 2.0, 3.0]
  linear_damping: [10.0, 10.0, 20.0, 2.0, 2.0, 2.0]
  quadratic_damping: [60.0, 60.0, 150.0, 10.0, 10.0, 10.0]
