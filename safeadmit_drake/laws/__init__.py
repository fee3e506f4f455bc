"""Control laws as pure numpy functions, testable without Drake."""
