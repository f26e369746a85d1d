%YAML:1.0
---
imageSize: [ 1e12, 480 ]
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 518., 0., 313., 0., 518., 249., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ -0.05, 0.07, 0., 0., -0.14, 0., 0., -0.14 ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 518., 0., 327., 0., 518., 261., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.2, 0., 0., -0.2 ]
