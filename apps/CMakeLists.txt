# The single-binary CLI `seamgen`.
