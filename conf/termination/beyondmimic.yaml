# BeyondMimic's z-only terminations. Each term: {type (default = key), patience_s, parameters}.
terms:
  anchor_height_error: {threshold: 0.25}
  anchor_gravity_error: {threshold: 0.8}
  body_height_error:
    threshold: 0.25
