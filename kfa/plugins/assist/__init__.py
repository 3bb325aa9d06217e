"""Assist plugins (kfa.env.assist): which training environments get the upward get-up force."""
