# No metric logging.
kind: none
