"""The patient's longitudinal report: JSON, and a printable HTML document with Plotly charts."""
