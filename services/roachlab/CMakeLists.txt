# (lead: in progress)
