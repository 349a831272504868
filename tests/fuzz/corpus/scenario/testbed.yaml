# Multi-terrain testbed of the paper (Figure 11, sec 5.1): 8.6 m long, 0.91 m wide
# (145% of Weaver's 0.63 m start-up width). Maximum height differences from the caption:
# C 113%, D 28%, E 11%, F 72% of the 0.2 m ground clearance.
# The paper gives neither the segment lengths nor the slope angle; the lengths below are read
# off the proportions of Figure 11 and sum to 8.6 m, and the ramp of B is 10 deg (0.14 m high
# at its crest). Block and stone sizes are chosen to look like the photographs (Figure 1a).
# `seed` is the default terrain draw; a run's terrain seed draws another from the same rules.
name: testbed
width: 0.91
seed: 11
# Straight centre line from the start area to past the end of segment G.
waypoints:
  - [0.0, 0.0]
  - [9.2, 0.0]
segments:
  - {name: A, type: flat, length: 1.4, surface: wood}
  - {name: B, type: slope, length: 1.6, angle_deg: 10.0}
  # Wooden blocks of various heights on a 0.2 m grid, sharp-edged, random per terrain seed:
  # the highest is 113 % of the ground clearance, and no two neighbouring blocks (nor a block
  # and the floor at either end) differ by more than the largest stride height of Table 2
  # (0.1318 m), so every step can be stepped onto.
  - {name: C, type: blocks, length: 1.2, max_height: 0.226, block_size: 0.2, max_step: 0.1318}
  # "A mixture of sand, pebbles, river stones, crumbled concrete and bigger stones": grain
  # friction of gravel (D, F) and sand (E) from their friction angles (scenario.cc); F's bigger
  # stones about as wide as the 0.144 m relief is high. Loose pebbles (Wentworth's pebble class
  # is 4-64 mm) lie on all three as free bodies; how many the paper's testbed had is not given,
  # the densities are chosen (docs/paper_to_code.md): 17 stones, about what MuJoCo's
  # constraint buffer and the 2-core budget allow (each stone adds six degrees of freedom and
  # several heightfield contacts; 38 stones overflowed 1600 constraint rows).
  - {name: D, type: rough, length: 1.2, max_height: 0.056, feature_size: 0.08, surface: gravel,
     stones: {density: 8, size_min: 0.02, size_max: 0.05}}
  - {name: E, type: rough, length: 1.0, max_height: 0.022, feature_size: 0.05, surface: sand,
     stones: {density: 3, size_min: 0.02, size_max: 0.04}}
  - {name: F, type: rough, length: 1.2, max_height: 0.144, feature_size: 0.15, surface: gravel,
     stones: {density: 5, size_min: 0.03, size_max: 0.064}}
  - {name: G, type: flat, length: 1.0, surface: wood}
