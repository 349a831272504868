# Outdoor high-grass course of the paper (sec 5.3, Figure 1b): flat plastic (A), then uneven
# ground (B) and almost even ground (C), both under grass of about Weaver's body height.
# The paper gives no lengths, widths or relief heights: A 2 m, B and C 3 m each, a 1.5 m wide
# strip, B 0.05 m and C 0.01 m maximum height difference, grass 0.25 m high.
name: grass
width: 1.5
seed: 53
waypoints:
  - [0.0, 0.0]
  - [8.6, 0.0]
segments:
  - {name: A, type: flat, length: 2.0, surface: plastic}
  - name: B
    type: rough
    length: 3.0
    surface: soil
    max_height: 0.05
    feature_size: 0.15
    grass: {height: 0.25, density: 1000, drag: 2.0}
  - name: C
    type: rough
    length: 3.0
    surface: soil
    max_height: 0.01
    feature_size: 0.2
    grass: {height: 0.25, density: 1000, drag: 2.0}
