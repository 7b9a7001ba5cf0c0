# Board layout of the sensor unit: where each of the six inertial sensors sits and which device axis it
# senses. Paper II.B: the unit is 4 x 5 x 2 cm with two boards, the gyroscope tern and the accelerometer
# tern; it gives no coordinates (Fig. 3 is a photograph). [assumption] The device origin is the centre of
# the unit; the accelerometer board lies 5 mm below it, the gyroscope board 5 mm above; each tern's three
# mono-axial parts sit near the board's edges, 12 mm and 15 mm from the centre lines, so that every
# accelerometer has its own lever arm (docs/device-profile.md: board layout). Referenced from a scenario
# as `device: {board_layout: board_4x5cm}`; it replaces the profile's positions and axes by name.
name: board_4x5cm
size_mm: [40, 50, 20]            # [II.B] 4 x 5 cm board; 2 cm thick unit
sensors:
  - {name: acc_x, axis: x, position_mm: [12, 0, -5]}
  - {name: acc_y, axis: y, position_mm: [0, 15, -5]}
  - {name: acc_z, axis: z, position_mm: [-12, -15, -5]}
  - {name: gyro_x, axis: x, position_mm: [12, 0, 5]}
  - {name: gyro_y, axis: y, position_mm: [0, 15, 5]}
  - {name: gyro_z, axis: z, position_mm: [-12, -15, 5]}
