image_width: [640
camera_matrix: {