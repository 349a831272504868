robot: [unclosed
  - {a: 1
