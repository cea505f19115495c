"""What is built on curvature.

Geodesic distance, curvature flow, multi-scale curvature, ridge and valley lines, segmentation,
shape analysis, curvature-adaptive remeshing.
"""
