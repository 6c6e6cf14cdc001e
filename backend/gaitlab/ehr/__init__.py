"""The EHR interface: FHIR R4 Bundles of a patient or a visit, and pushes to the EHR's FHIR server."""
