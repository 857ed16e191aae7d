"""What the skills see: camera geometry, head detection and pose, plane fits, tactile contours."""
