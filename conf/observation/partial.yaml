name: partial
