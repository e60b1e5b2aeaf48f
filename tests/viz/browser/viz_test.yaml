# gust_viz scene options for the browser test: fewer voxels so that a software rasteriser
# (headless chromium, no GPU) on a loaded CI machine draws a frame quickly.
max_voxels: 6000
