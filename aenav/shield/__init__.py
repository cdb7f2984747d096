from aenav.shield.filter import SafetyShield

__all__ = ["SafetyShield"]
