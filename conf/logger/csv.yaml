# Metrics as CSV files under <run dir>/csv/.
kind: csv
