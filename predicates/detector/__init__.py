"""The learned fastener-head detector: a small centre-heatmap net behind ``ScrewDetector``."""
