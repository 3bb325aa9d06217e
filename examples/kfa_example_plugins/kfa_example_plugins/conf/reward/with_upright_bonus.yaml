# BeyondMimic's reward set plus this package's upright bonus.
defaults:
  - beyondmimic
  - _self_
terms:
  upright_bonus: {weight: 0.5, height: 0.6}
