"""Importers of measured vibration records (UFF, TDMS, WAV, CSV, MATLAB, CWRU .mat) into core
records (:func:`~rotorcm.importers.formats.read_record`)."""

from rotorcm.importers.cwru import CwruRecord, read_cwru
from rotorcm.importers.formats import Format, detect_format, read_record
from rotorcm.importers.record import ImportedRecord, ImportOptions

__all__ = ["CwruRecord", "Format", "ImportOptions", "ImportedRecord", "detect_format",
           "read_cwru", "read_record"]
