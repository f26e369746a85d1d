%YAML:1.0
---
imageSize: [ 640, 480 ]
distortion_model: opencv
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 520., 0., 322., 0., 521., 238., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -2.0999999999999999e-01, 5.0000000000000003e-02,
       1.0000000000000000e-03, -5.0000000000000001e-04, 0. ]
