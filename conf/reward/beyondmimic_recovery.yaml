# BeyondMimic's reward set plus the recovery rewards r_rc (paper Table 3, "+ recovery task").
defaults:
  - beyondmimic
  - recovery_terms
  - _self_
